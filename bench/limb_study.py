"""The generated limb of tests/python/test_refinement_energy.py: a ring boundary 2, 4 or 6 profile edges from the
crease, on the body side (-) or the limb side (+), refined with the default energy and with the paper's pure flow.
Prints steps, how the run ended and the mean distance of the curve to the crease in edges.

    PYTHONPATH=build /usr/bin/python3 bench/limb_study.py
"""
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _segrefine  # noqa: E402
from meshes import limb  # noqa: E402

V, F, crease, h = limb()
z = V[F].mean(axis=1)[:, 2]
print("side  rings  energy        steps  end         distance (edges)")
for side in (-1, 1):
    for rings in (2, 4, 6):
        labels = (z > crease + side * rings * h).astype(np.int32)
        for name, options in (("default", {}), ("pure flow", {"search_width": 0, "fidelity": 0})):
            out = _segrefine.refine(V, F, labels, **options)
            points = np.vstack([c["points"] for c in out["curves"]])
            report = out["report"]
            print(f"{'+' if side > 0 else '-':>4}  {rings:5d}  {name:12s}  {report['steps']:5d}  {report['reason']:10s}  "
                  f"{np.abs(points[:, 2] - crease).mean() / h:.2f}")
