"""The refine entry point from Python: outputs, progress and cancel, inputs untouched, clear errors."""
import threading

import numpy as np
import pytest

import _segrefine
from meshes import grid


def disc_problem(n=30, radius=0.3):
    V, F = grid(n)
    V[:, :2] -= 0.5
    centroids = V[F].mean(axis=1)
    labels = (np.linalg.norm(centroids[:, :2], axis=1) < radius).astype(np.int32)
    return V, F, labels


def test_outputs_have_documented_shapes_and_lie_on_faces():
    V, F, labels = disc_problem()
    out = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=40)
    assert out["report"]["max_steps"] == 40
    assert out["face_labels"].shape == (len(F),) and out["face_labels"].dtype == np.int32
    assert out["vertex_labels"].shape == (len(V),)
    assert set(np.unique(out["face_labels"])) <= {0, 1}
    assert len(out["curves"]) == 1
    curve = out["curves"][0]
    assert curve["closed"] and curve["segments"] == (0, 1)
    closing = np.vstack([curve["points"], curve["points"][:1]])
    assert curve["length"] == pytest.approx(np.linalg.norm(np.diff(closing, axis=0), axis=1).sum(), rel=1e-12)
    np.testing.assert_allclose(curve["centroid"], curve["points"].mean(axis=0), atol=1e-12)
    k = len(curve["points"])
    assert curve["faces"].shape == (k,) and curve["barycentric"].shape == (k, 3)
    # Every point is the barycentric combination of its face's corners (tolerance: rounding, 1e-12).
    corners = V[F[curve["faces"]]]
    np.testing.assert_allclose(np.einsum("kc,kcd->kd", curve["barycentric"], corners), curve["points"], atol=1e-12)
    report = out["report"]
    for key in ("steps", "converged", "reason", "seconds", "band_size", "curve_count", "curve_length",
                "energy_before", "energy_after", "events"):
        assert key in report
    assert report["steps"] == 40 and report["curve_count"] == 1


def test_bare_product_is_measured_only_when_asked_and_changes_nothing():
    V, F, labels = disc_problem()
    plain = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=60)
    measured = _segrefine.detail.refine(V, F, labels, criterion="constriction", max_steps=60,
                                        measure_bare_product=True)
    assert plain["report"]["seconds"]["bare_product"] == 0
    assert measured["report"]["seconds"]["bare_product"] > 0
    np.testing.assert_array_equal(plain["vertex_labels"], measured["vertex_labels"])
    np.testing.assert_array_equal(plain["curves"][0]["points"], measured["curves"][0]["points"])


def test_interfaces_stepped_once_give_the_flow_of_both_sides():
    # Four quadrants: a four-phase junction and two-phase interfaces (LevelSetFlow's test covers the details).
    V, F = grid(40)
    c = V[F].mean(axis=1) - 0.5
    labels = ((c[:, 0] > 0).astype(np.int32) + 2 * (c[:, 1] > 0)).astype(np.int32)
    once = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=120)
    both = _segrefine.detail.refine(V, F, labels, criterion="constriction", max_steps=120,
                                    evolve_interfaces_once=False)
    np.testing.assert_array_equal(once["vertex_labels"], both["vertex_labels"])
    assert len(once["curves"]) == len(both["curves"]) >= 4
    for a, b in zip(once["curves"], both["curves"]):
        np.testing.assert_allclose(a["points"], b["points"], atol=1e-12)


def test_inputs_are_not_modified():
    V, F, labels = disc_problem()
    copies = V.copy(), F.copy(), labels.copy()
    _segrefine.refine(V, F, labels, criterion="constriction", max_steps=5)
    for original, copy in zip((V, F, labels), copies):
        np.testing.assert_array_equal(original, copy)


def test_progress_reports_curves_and_cancel_raises():
    V, F, labels = disc_problem()
    seen = []

    def progress(fraction, curves):
        seen.append((fraction, len(curves)))
        return len(seen) < 2

    with pytest.raises(_segrefine.Cancelled):
        _segrefine.refine(V, F, labels, criterion="constriction", max_steps=200, reinit_interval=10,
                          progress=progress)
    assert len(seen) == 2
    assert 0 < seen[0][0] < seen[1][0] <= 1
    assert seen[0][1] == 1


def test_progress_follows_the_convergence_and_ends_at_one():
    # The fraction is the convergence's (the motion per period falling toward the tolerance), not the steps over the
    # safety cap: halfway through a converging run it is well past the steps' share, and 1 only at the end.
    V, F, labels = disc_problem()
    seen = []
    out = _segrefine.refine(V, F, labels, criterion="constriction",
                            progress=lambda fraction, curves: seen.append(fraction) or True)
    report = out["report"]
    assert report["reason"] == "stationary"
    assert len(seen) == report["reinitialisations"] + 1
    assert all(a <= b for a, b in zip(seen, seen[1:])), "never decreasing"
    assert seen[-1] == 1 and max(seen[:-1]) < 1
    assert seen[len(seen) // 2] > max(0.3, 2 * report["steps"] / report["max_steps"])


def test_gil_is_released_while_refining():
    V, F, labels = disc_problem(n=60)
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        _segrefine.refine(V, F, labels, criterion="constriction", max_steps=300, convergence_tolerance=0)
    finally:
        done.set()
        thread.join()
    assert len(ticks) > 5


@pytest.mark.parametrize("kwargs, message", [
    (dict(criterion="colour?"), "criterion must be"),
    (dict(scheme="implicit"), "scheme must be"),
    (dict(criterion="custom"), "needs indicator"),
    (dict(band_rings=2), "band_rings must be at least 3"),
    (dict(time_step=float("nan")), "time_step must be finite"),
    (dict(explicit_stability=0.0), r"explicit_stability must lie in \(0, 1\]"),
    (dict(max_steps=-2), r"max_steps must be -1 \(automatic\) or non-negative"),
])
def test_bad_options_raise_value_error(kwargs, message):
    V, F, labels = disc_problem(n=8)
    with pytest.raises(ValueError, match=message):
        _segrefine.refine(V, F, labels, **kwargs)


def test_bad_labels_raise_value_error():
    V, F, labels = disc_problem(n=8)
    with pytest.raises(ValueError, match=r"face_labels must have shape \(128,\)"):
        _segrefine.refine(V, F, labels[:-1])
    bad = labels.copy()
    bad[3] = -4
    with pytest.raises(ValueError, match=r"face_labels\[3\] = -4 is not a label"):
        _segrefine.refine(V, F, bad)
    with pytest.raises(ValueError, match="must be an integer array"):
        _segrefine.refine(V, F, labels.astype(np.float64))


def test_concavity_on_non_orientable_mesh_is_a_clear_error():
    # Moebius strip: 40 x 4 grid glued with a twist.
    ns, nt = 40, 4
    s, t = np.meshgrid(np.arange(ns) / ns, np.arange(nt + 1) / nt)
    angle = 2 * np.pi * s
    w = t - 0.5
    V = np.column_stack([((1 + 0.3 * w * np.cos(angle / 2)) * np.cos(angle)).ravel(),
                         ((1 + 0.3 * w * np.cos(angle / 2)) * np.sin(angle)).ravel(),
                         (0.3 * w * np.sin(angle / 2)).ravel()])

    def vid(i, j):
        if i == ns:
            i, j = 0, nt - j
        return j * ns + i

    F = []
    for j in range(nt):
        for i in range(ns):
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i, j + 1), vid(i + 1, j + 1)
            F += [[a, b, d], [a, d, c]]
    F = np.array(F, dtype=np.int32)
    labels = ((np.arange(len(F)) % (2 * ns)) // 2 < ns // 2).astype(np.int32)  # two halves along the strip
    with pytest.raises(ValueError, match="non-orientable"):
        _segrefine.refine(V, F, labels)
    out = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=10)
    assert out["report"]["steps"] == 10


def test_single_segment_is_stationary_at_once():
    # No boundary: nothing can move, so the run ends before the first step instead of stepping to the cap.
    V, F, _ = disc_problem()
    out = _segrefine.refine(V, F, np.full(len(F), 7, dtype=np.int32))
    report = out["report"]
    assert (report["steps"], report["converged"], report["reason"]) == (0, True, "no boundaries")
    assert np.all(out["face_labels"] == 7) and np.all(out["vertex_labels"] == 7) and out["curves"] == []
