"""What the batch tests share: a small generated dataset (closed blobs, icospheres with smooth radial bumps, saved
as OFF, each with a jagged two- or three-segment initial labelling and a clean reference, and the manifest) and the
batch command on the staged package."""
import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from meshes import icosphere

REPO = Path(__file__).resolve().parents[2]
# The staged package with the module beside it (CMake's python_stage).
STAGE = (Path(os.environ.get("SEGREFINE_BUILD", REPO / "build")) / "python").resolve()
ENV = {**os.environ, "PYTHONPATH": str(STAGE)}
BATCH = [sys.executable, "-m", "segrefine.batch"]


def run_batch(*args, timeout=120):
    return subprocess.run([*BATCH, *map(str, args)], capture_output=True, text=True, env=ENV, timeout=timeout)


def read_summary(out):
    with open(Path(out) / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def blob(level, seed):
    V, F = icosphere(level)
    rng = np.random.default_rng(seed)
    bumps = rng.normal(size=(3, 3))
    radius = 1 + 0.15 * np.sin(V @ bumps).sum(axis=1)
    return V * radius[:, None], F


def labellings(V, F, segments, seed):
    """(initial, reference) face labels: bands across z; the initial one's boundaries zigzag."""
    centroid = V[F].mean(axis=1)
    angle = np.arctan2(centroid[:, 1], centroid[:, 0])
    cuts = np.linspace(-1, 1, segments + 1)[1:-1]
    wobble = 0.15 * np.sign(np.sin(7 * angle + seed))
    initial = np.searchsorted(cuts, centroid[:, 2] + wobble).astype(np.int32)
    reference = np.searchsorted(cuts, centroid[:, 2]).astype(np.int32)
    return initial, reference


def write_off(path, V, F):
    with open(path, "w") as f:
        f.write(f"OFF\n{len(V)} {len(F)} 0\n")
        np.savetxt(f, V, fmt="%.17g")
        np.savetxt(f, np.column_stack([np.full(len(F), 3), F]), fmt="%d")


def write_dataset(folder, count, level=3, broken=None):
    """`count` rows under `folder`; row `broken` (an index) gets a truncated OFF file. Returns the manifest path."""
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for i in range(count):
        V, F = blob(level, seed=i)
        initial, reference = labellings(V, F, segments=2 + i % 2, seed=i)
        write_off(folder / f"blob{i}.off", V, F)
        if i == broken:
            text = (folder / f"blob{i}.off").read_text()
            (folder / f"blob{i}.off").write_text(text[:len(text) // 2])
        np.savetxt(folder / f"blob{i}.seg", initial, fmt="%d")
        np.savetxt(folder / f"blob{i}_truth.seg", reference, fmt="%d")
        rows.append([f"blob{i}.off", f"blob{i}.seg", f"blob{i}_truth.seg"])
    manifest = folder / "manifest.csv"
    with open(manifest, "w", newline="") as f:
        csv.writer(f).writerows([["mesh", "labels", "truth"], *rows])
    return manifest
