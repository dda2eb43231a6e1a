# SPDX-License-Identifier: GPL-3.0-or-later
"""A stand-in for _segrefine.refine with the same signature and result layout, for the add-on's own tests: it keeps
the labels and returns one open 2-point curve along every mesh edge between two labels (points exactly on the
surface). It tests the add-on's input and output layers independently of the flow. It has no options_schema(), so
the add-on reads the options from the staged options_schema.json, as when the compiled module does not load; it
records the options it is given and has no defaults of its own."""
import numpy as np


class Cancelled(Exception):
    pass


__version__ = "fake"
python_version = "fake"
calls = []


def refine(V, F, face_labels, *, criterion, vertex_colours=None, corner_colours=None, progress=None, **options):
    V = np.asarray(V)
    F = np.asarray(F)
    face_labels = np.asarray(face_labels)
    if V.dtype != np.float64 or V.ndim != 2 or V.shape[1] != 3:
        raise ValueError("V must be float64 (n, 3)")
    if F.dtype != np.int32 or F.ndim != 2 or F.shape[1] != 3:
        raise ValueError("F must be int32 (m, 3)")
    if face_labels.dtype != np.int32 or face_labels.shape != (len(F),):
        raise ValueError("face_labels must be int32 (m,)")
    if not np.isfinite(V).all():
        raise ValueError("vertex %d has a NaN or Inf coordinate" % int(np.flatnonzero(~np.isfinite(V).all(1))[0]))
    if criterion == "colour" and vertex_colours is None and corner_colours is None:
        raise ValueError("colour criterion without colours")
    calls.append(dict(criterion=criterion, vertex_colours=vertex_colours, corner_colours=corner_colours,
                      face_labels=face_labels.copy(), **options))
    labels = np.where(face_labels < 0, 0, face_labels).astype(np.int32)
    edges = {}
    for face, tri in enumerate(F):
        for k in range(3):
            a, b = int(tri[k]), int(tri[(k + 1) % 3])
            edges.setdefault((min(a, b), max(a, b)), []).append((face, k))
    curves = []
    for (a, b), owners in edges.items():
        if len(owners) == 2 and labels[owners[0][0]] != labels[owners[1][0]]:
            face, k = owners[0]
            bary = np.zeros((2, 3))
            bary[0, k] = 1.0
            bary[1, (k + 1) % 3] = 1.0
            if F[face][k] != a:
                bary = bary[::-1]
            curves.append({"points": V[[a, b]].copy(), "faces": np.array([face, face], np.int32),
                           "barycentric": bary, "edges": np.array([-1, -1], np.int32), "closed": False,
                           "segments": (int(labels[owners[0][0]]), int(labels[owners[1][0]]))})
    steps = 10
    for step in range(steps):
        if progress is not None and progress(step / steps, curves[: max(1, len(curves) * (step + 1) // steps)]) \
                is False:
            raise Cancelled("cancelled")
    vertex_labels = np.full(len(V), -1, np.int32)
    vertex_labels[F[:, 0]] = labels
    vertex_labels[F[:, 1]] = labels
    vertex_labels[F[:, 2]] = labels
    report = {"steps": steps, "converged": True, "reason": "fake", "seconds": 0.0, "band_size": 0,
              "curve_count": len(curves), "curve_length": float(sum(np.linalg.norm(c["points"][1] - c["points"][0])
                                                                     for c in curves)),
              "energy_before": 0.0, "energy_after": 0.0, "events": []}
    return {"face_labels": labels, "vertex_labels": vertex_labels, "curves": curves, "report": report}


def segment_sdf(V, F, clusters=5, smoothing=0.26):
    V = np.asarray(V)
    F = np.asarray(F)
    heights = V[F].mean(axis=1)[:, 2]
    edges = np.quantile(heights, np.linspace(0, 1, clusters + 1)[1:-1])
    return np.searchsorted(edges, heights).astype(np.int32)
