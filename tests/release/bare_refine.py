# SPDX-License-Identifier: GPL-3.0-or-later
"""Imports the release module from an unpacked package and refines a two-part sphere with it:

    python3 tests/release/bare_refine.py PACKAGE_DIR

Needs numpy only (scripts/bare_bookworm.sh runs it in a bare Debian). Exits 0 when the refined labels and the
curve are sane."""
import sys

import numpy as np


def icosphere(subdivisions):
    """Unit icosphere: vertices (n, 3) float64, faces (m, 3) int32, outward."""
    t = (1 + 5 ** 0.5) / 2
    vertices = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
                (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    vertices = [np.array(v, float) / np.linalg.norm(v) for v in vertices]
    for _ in range(subdivisions):
        midpoints, finer = {}, []
        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoints:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                midpoints[key] = len(vertices) - 1
            return midpoints[key]
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = finer
    return np.array(vertices), np.array(faces, np.int32)


sys.path.insert(0, sys.argv[1])
import _segrefine  # noqa: E402  (from the package directory)

V, F = icosphere(3)
# Two parts split by a tilted plane: a zigzag boundary along mesh edges.
labels = (V[F].mean(axis=1) @ np.array([0.3, 0.2, 1.0]) > 0.1).astype(np.int32)
out = _segrefine.refine(V, F, labels, max_steps=200)
refined, curves, report = out["face_labels"], out["curves"], out["report"]
try:  # a C++ exception crosses the module's own libstdc++ and the system's unwinder to Python
    _segrefine.refine(V, F, labels[:-1])
    raised = False
except ValueError:
    raised = True
radii = np.concatenate([np.linalg.norm(c["points"], axis=1) for c in curves]) if curves else np.empty(0)
checks = {
    "labels keep their shape and values": refined.shape == labels.shape and set(np.unique(refined)) == {0, 1},
    "one closed curve": len(curves) == 1 and bool(curves[0]["closed"]),
    "curve points on the surface": radii.size > 0 and bool(np.all((radii > 0.95) & (radii < 1.0 + 1e-9))),
    "steps were taken": report["steps"] > 0,
    "the energy (boundary length) went down": report["energy_after"] < report["energy_before"],
    "too few labels raise ValueError": raised,
}
print("bare_refine: %s from %s, %d vertices, %d faces, %d steps (%s), curve of %d points" % (
    _segrefine.__name__, _segrefine.__file__, len(V), len(F), report["steps"], report["reason"], radii.size))
for name, ok in checks.items():
    print("bare_refine: %s %s" % ("ok    " if ok else "FAILED", name))
sys.exit(0 if all(checks.values()) else 1)
