"""Time refine() on the two ~20K-vertex PSB meshes of docs/benchmarks.md (models 102, 282) from their CGAL SDF
segmentations, engine defaults: CPU and wall time, the report's seconds breakdown and the step / bare-product ratio.

    PYTHONPATH=build /usr/bin/python3 bench/psb_timing.py [--psb ../shared/data/psb] [--set KEY=VALUE ...]
"""
import argparse
import ast
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
parser = argparse.ArgumentParser()
parser.add_argument("--psb", default=str(ROOT.parent / "shared" / "data" / "psb"))
parser.add_argument("--build", default=str(ROOT / "build"))
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="an engine option, e.g. --set max_steps=1000 (a Python literal)")
args = parser.parse_args()
sys.path.insert(0, args.build)
import _segrefine as s  # noqa: E402

psb = pathlib.Path(args.psb)
options = {key: ast.literal_eval(value) for key, value in (item.split("=", 1) for item in args.set)}
for m in [102, 282]:
    V, F = s.read_mesh(str(psb / "off" / f"{m}.off"))
    lab = np.loadtxt(psb / "seg" / "CGAL_SDF_k5_l0.26" / f"{m}.seg", dtype=np.int32)
    c0, w0 = time.process_time(), time.time()
    out = s.detail.refine(V, F, lab, **options)  # takes measure_bare_product beside refine()'s options
    r = out["report"]
    print(m, len(V), "vertices: cpu", round(time.process_time() - c0, 2), "s, wall", round(time.time() - w0, 2),
          "s, steps", r["steps"], "converged", r["converged"], {k: float(f"{v:.3g}") for k, v in r["seconds"].items()},
          "reinitialisations", r["reinitialisations"], "band builds", r["band_rebuilds"], "mass-scaled vertices",
          r["mass_scaled_vertices"], "step/bare",
          round(r["seconds"]["steps"] / r["steps"] / r["seconds"]["bare_product"], 1) if r["seconds"]["bare_product"] else
          "(--set measure_bare_product=True)")
