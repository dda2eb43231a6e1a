"""Segments that meet at junctions, refined with the default options: how many steps the flow takes after the search,
how much of the area it relabels there, how long the run and its search take (CPU s, the report's
seconds), and how far apart the curves of two resolutions end.

- "pinch": an icosphere's cap (z > 0.5) inside a hemisphere tilted 25 degrees; the band between them is 1-2 edges
  wide on one side at level 4, so J takes the band's thin side away and the cap meets the third segment there
  (`test_a_segment_pinched_between_two_others_is_refined_by_the_search`).
- "blob": an icosphere with six random bumps (seed 1), its regions cut by two random planes (three segments, two
  junctions), at 20K and 80K faces (levels 5 and 6).

    PYTHONPATH=build /usr/bin/python3 bench/junction_study.py
"""
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _segrefine  # noqa: E402
from meshes import icosphere, mean_edge_length, polyline_distance  # noqa: E402


def face_areas(V, F):
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def run(V, F, labels):
    """The default refinement and the search alone: (result, share of the area the flow relabels after the search)."""
    searched = _segrefine.refine(V, F, labels, max_steps=0)["face_labels"]
    out = _segrefine.refine(V, F, labels)
    area = face_areas(V, F)
    return out, area[searched != out["face_labels"]].sum() / area.sum()


def line(name, level, F, out, relabelled):
    report = out["report"]
    return (f"{name:6s} {level:5d} {len(F):6d}  {report['steps']:5d}  {report['reason']:10s}  "
            f"{report['search']['sweeps']:6d}  {relabelled:9.4f}  {report['seconds']['total']:5.2f}  "
            f"{report['seconds']['search']:8.2f}")


def bumpy_blob(level, rng_state):
    rng = np.random.default_rng(rng_state)
    centres = rng.normal(size=(6, 3))
    centres /= np.linalg.norm(centres, axis=1, keepdims=True)
    heights, widths = rng.uniform(-0.25, 0.35, 6), rng.uniform(0.25, 0.5, 6)
    V, F = icosphere(level)
    unit = V / np.linalg.norm(V, axis=1, keepdims=True)
    radius = 1 + sum(a * np.exp(-(1 - unit @ c) / w ** 2) for a, c, w in zip(heights, centres, widths))
    return V * radius[:, None], F, unit, rng


print("case   level  faces  steps  end         sweeps  relabelled  CPU s  search s  |  coarse to fine: mean  max "
      "(coarse edges)")
tilt = np.radians(25)
for level in (4, 5, 6):
    V, F = icosphere(level)
    c = V[F].mean(axis=1)
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    labels = np.where(c[:, 2] > 0.5, 2, np.where(c @ [np.sin(tilt), 0, np.cos(tilt)] > 0, 1, 0)).astype(np.int32)
    print(line("pinch", level, F, *run(V, F, labels)), flush=True)

curves = []
for level in (5, 6):
    V, F, unit, rng = bumpy_blob(level, 1)
    for _ in range(3):  # the planes of the fourth draw: a band that pinches off next to the cap
        rng.normal(size=3), rng.uniform(), rng.normal(size=3)
    n, offset, m = rng.normal(size=3), rng.uniform(-0.5, 0.5), rng.normal(size=3)
    n, m = n / np.linalg.norm(n), m / np.linalg.norm(m)
    c = unit[F].mean(axis=1)
    labels = ((c @ n > offset).astype(np.int32) + 2 * (c @ m > 0.1)).astype(np.int32)
    out, relabelled = run(V, F, labels)
    curves.append((out["curves"], mean_edge_length(V, F)))
    text = line("blob", level, F, out, relabelled)
    if level == 6:
        (coarse, h), (fine, _) = curves
        points = np.vstack([cv["points"] for cv in coarse])
        d = np.min([polyline_distance(points, cv["points"], cv["closed"]) for cv in fine], axis=0)
        text += f"  |  {d.mean() / h:.3f}  {d.max() / h:.3f}"
    print(text, flush=True)
