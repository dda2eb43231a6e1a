"""The bump blob of tests/python/meshes.py at 20K and 80K faces (icosphere levels 5 and 6), each start region
refined with the default options: steps, how the run ended, CPU seconds, and how far the coarse curve is from the
fine one (mean and largest, in coarse mean edge lengths) with their length ratio. Starts 0.5 and 0.62 lie below
and at the crease (z about 0.62 on the unit sphere); 0.85 lies on the convex shoulder, with no crease in its tube.

    PYTHONPATH=build /usr/bin/python3 bench/resolution_study.py
"""
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _segrefine  # noqa: E402
from meshes import bump_blob, mean_edge_length, polyline_distance  # noqa: E402

print("start  faces   steps  end         CPU s  |  coarse to fine: mean  max (coarse edges)  length ratio")
for start in (0.5, 0.62, 0.85):
    runs = []
    for level in (5, 6):
        V, F = bump_blob(level)
        unit = V / np.linalg.norm(V, axis=1, keepdims=True)
        out = _segrefine.refine(V, F, (unit[F].mean(axis=1)[:, 2] > start).astype(np.int32))
        report = out["report"]
        runs.append((out["curves"], mean_edge_length(V, F)))
        line = (f"{start:5.2f}  {len(F):6d}  {report['steps']:5d}  {report['reason']:10s}  "
                f"{report['seconds']['total']:5.2f}")
        if level == 6:
            (coarse, h), (fine, _) = runs
            d = polyline_distance(np.vstack([c["points"] for c in coarse]), np.vstack([c["points"] for c in fine]))
            ratio = sum(c["length"] for c in coarse) / sum(c["length"] for c in fine)
            line += f"  |  {d.mean() / h:.3f}  {d.max() / h:.3f}  {ratio:.4f}"
        print(line, flush=True)
