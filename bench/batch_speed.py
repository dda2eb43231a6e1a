"""Rows per second of the PSB subset (CGAL SDF segmentations, engine defaults) through segrefine.batch with 1 and 2
LocalCluster workers, against a plain sequential loop over `segrefine refine`. Every run writes labels, curves and
report; no references (the CLI loop scores nothing), so both do the same work. Wall times of whole commands: the
batch's include starting Python, Dask and its cluster.

    /usr/bin/python3 bench/batch_speed.py [--psb ../shared/data/psb] [--build build] [--limit N]
"""
import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
parser = argparse.ArgumentParser()
parser.add_argument("--psb", default=str(ROOT.parent / "shared" / "data" / "psb"))
parser.add_argument("--build", default=str(ROOT / "build"))
parser.add_argument("--segmentation", default="CGAL_SDF_k5_l0.26")
parser.add_argument("--limit", type=int, default=0, help="the first N models only (0: all)")
args = parser.parse_args()
if not pathlib.Path(args.psb).is_dir():
    print(f"skipped: no PSB subset at {args.psb}")
    sys.exit(0)
build = pathlib.Path(args.build).resolve()
sys.path.insert(0, str(build / "python"))
from segrefine.manifest import psb_manifest  # noqa: E402

work = pathlib.Path(tempfile.mkdtemp(prefix="batch_speed_"))
manifest = work / "manifest.csv"
psb_manifest(args.psb, args.segmentation, manifest)
with open(manifest, newline="") as f:
    rows = [(r["mesh"], r["labels"]) for r in csv.DictReader(f)]
rows = rows[:args.limit] if args.limit else rows
with open(manifest, "w", newline="") as f:
    csv.writer(f).writerows([("mesh", "labels"), *rows])


def timed(command, **kwargs):
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kwargs)
    return time.perf_counter() - start


def cli_loop():
    out = work / "cli"
    out.mkdir()
    start = time.perf_counter()
    for mesh, labels in rows:
        name = pathlib.Path(mesh).stem
        timed([str(build / "segrefine"), "refine", mesh, "--labels", labels, "--out-labels", out / f"{name}.seg",
               "--out-curves", out / f"{name}.curves.obj", "--report", out / f"{name}.report.json"], cwd=work)
    return time.perf_counter() - start


def batch(workers):
    env = {**os.environ, "PYTHONPATH": str(build / "python")}
    return timed([sys.executable, "-m", "segrefine.batch", manifest, "--out", work / f"batch{workers}",
                  "--workers", str(workers)], env=env)


def core_cpu_seconds(out):
    """The engine's CPU seconds summed over the reports in `out`: the same work in every configuration, so a wall
    time far above it is waiting for a core."""
    parts = ("precompute", "flow", "output")
    return sum(sum(json.loads(p.read_text())["seconds"][k] for k in parts) for p in out.glob("*.report.json"))


print(f"{len(rows)} PSB models ({args.segmentation}), load average before {os.getloadavg()[0]:.1f}")
seconds = {"CLI loop": cli_loop(), "batch, 1 worker": batch(1), "batch, 2 workers": batch(2)}
outs = dict(zip(seconds, ("cli", "batch1", "batch2")))
for name, s in seconds.items():
    print(f"{name:17s} {s:7.1f} s  {len(rows) / s:5.2f} rows/s  {seconds['CLI loop'] / s:5.2f}x the CLI loop  "
          f"(core CPU {core_cpu_seconds(work / outs[name]):.1f} s)")
print(f"2 workers / 1 worker: {seconds['batch, 1 worker'] / seconds['batch, 2 workers']:.2f}x; load average after "
      f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; outputs in {work}")
