"""Why the flow uses the weak (P1) divergence: composed with the paper's W_grad, the paper's W_div (Eq. 10) has
growing modes on irregular meshes, so the level-set flow built on it fragments there; the weak form does not."""
import numpy as np
import pytest

import _segrefine
from meshes import grid, icosphere, irregular_grid


def interior(V):
    return np.all((V[:, :2] > 1e-9) & (V[:, :2] < 1 - 1e-9), axis=1)


def test_paper_divergence_of_gradient_has_growing_modes_on_irregular_meshes():
    # Regular grid: W_div W_grad is a dissipative Laplacian (all eigenvalues of the interior block have real
    # part < 0). Jittered, random diagonals: eigenvalues with large positive real part appear.
    for (V, F), grows in [(grid(20), False), (irregular_grid(20, np.random.default_rng(1), jitter=0.4, warp=1.0), True)]:
        L = (_segrefine.divergence_operator(V, F) @ _segrefine.gradient_operator(V, F)).toarray()
        keep = interior(V)
        largest = np.linalg.eigvals(L[np.ix_(keep, keep)]).real.max()
        h = np.quantile(np.linalg.norm(V[F[:, [1, 2, 0]]] - V[F], axis=2), 0.1)
        assert (largest * h * h > 1.0) == grows, largest * h * h


def circle_problem():
    """A disc of radius 0.5 on a jittered 60 x 60 grid of [-1, 1]^2, and a stable explicit step (0.1 h_10^2)."""
    V, F = irregular_grid(60, np.random.default_rng(1), jitter=0.4, warp=1.0)
    V[:, :2] = 2 * V[:, :2] - 1
    labels = (np.linalg.norm(V[F].mean(axis=1)[:, :2], axis=1) < 0.5).astype(np.int32)
    h10 = np.quantile(np.linalg.norm(V[F[:, [1, 2, 0]]] - V[F], axis=2), 0.1)
    return V, F, labels, 0.1 * h10 ** 2


def test_weak_divergence_keeps_a_shrinking_circle_round_on_an_irregular_mesh():
    V, F, labels, dt = circle_problem()
    T = 0.06
    out = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=0, search_width=0)
    r0 = np.linalg.norm(out["curves"][0]["points"][:, :2], axis=1).mean()
    out = _segrefine.refine(V, F, labels, criterion="constriction", time_step=dt, max_steps=int(T / dt),
                            convergence_tolerance=0, search_width=0, fidelity=0)  # the paper's pure flow
    assert len(out["curves"]) == 1
    r = np.linalg.norm(out["curves"][0]["points"][:, :2], axis=1)
    h = 2 / 60
    # Curve-shortening: r^2 = r0^2 - 2t, within a third of an edge; round within a fifth of an edge.
    assert abs(r.mean() - np.sqrt(r0 ** 2 - 2 * T)) < h / 3
    assert r.std() < h / 5


def test_paper_divergence_diverges_on_the_same_circle_and_says_so():
    # The paper's W_div is unstable on this irregular mesh at the step the weak form takes: phi grows without bound,
    # and the run stops with the reason instead of returning fragments.
    V, F, labels, dt = circle_problem()
    with pytest.raises(ValueError, match="diverged: the paper's W_div is unstable"):
        _segrefine.refine(V, F, labels, criterion="constriction", divergence="paper", time_step=dt, max_steps=400,
                          convergence_tolerance=0)


def test_too_large_explicit_step_is_an_error_not_a_result():
    # An explicit step 3x the regular grid's limit: phi blows up within a few periods; the run names time_step.
    V, F = grid(30)
    V[:, :2] -= 0.5
    labels = (np.linalg.norm(V[F].mean(axis=1)[:, :2], axis=1) < 0.3).astype(np.int32)
    with pytest.raises(ValueError, match="time_step .* is too large for this mesh"):
        _segrefine.refine(V, F, labels, time_step=0.5 / 30 ** 2, max_steps=400)


def test_automatic_steps_are_stable_on_distorted_meshes():
    # The automatic explicit step runs at 0.9 of its stability bound (with mass scaling for the stiffest 5% of
    # vertices): on strongly jittered and warped grids with a bumpy height and 3-6 Voronoi segments, both schemes
    # keep every curve point finite, J never rises from one period to the next by more than reinitialisation noise
    # (1% for the paper's pure flow, 2.5% under the default energy, whose held vertices add their own jitter), and J
    # falls over the run (energy_before is the input's J).
    for seed in range(4):
        rng = np.random.default_rng(seed)
        V, F = irregular_grid(40, rng, jitter=0.45, warp=2.0)
        V[:, 2] = 0.1 * np.sin(6 * V[:, 0]) * np.cos(5 * V[:, 1])
        centres = rng.random((rng.integers(3, 7), 2))
        centroids = V[F].mean(axis=1)[:, :2]
        labels = np.argmin(((centroids[:, None] - centres[None]) ** 2).sum(-1), axis=1).astype(np.int32)
        for scheme in ("explicit", "semi_implicit"):
            for energy_options, noise in (({"search_width": 0, "fidelity": 0}, 0.01), ({}, 0.025)):
                out = _segrefine.refine(V, F, labels, scheme=scheme, **energy_options)
                report = out["report"]
                assert all(np.isfinite(c["points"]).all() for c in out["curves"])
                energy = np.array(report["energy_history"])
                assert np.max(np.diff(energy) / energy[:-1]) < noise, (seed, scheme, energy_options)
                assert report["energy_after"] < 0.9 * report["energy_before"], (seed, scheme)


@pytest.mark.parametrize("scheme", ["explicit", "semi_implicit"])
@pytest.mark.parametrize("scale, speed", [(1.0, {"balloon": 1000.0}), (1000.0, {"balloon": 1.0}),
                                          (1.0, {"fidelity": 100.0})])
def test_a_fast_area_speed_for_the_mesh_keeps_the_step_stable(scheme, scale, speed):
    # The balloon and fidelity speeds are stepped explicitly: the automatic step keeps a front within 0.1 mean
    # edges per step, so a balloon of 1000 on a unit sphere of 1280 faces (1000 x its curvature), or a model in
    # millimetres with a balloon meant for metres, runs as a slower balloon does. The seed is the cap z > 0; the
    # balloon grows it over the rest (the unlabelled phase vanishes) and the fidelity holds it where it is.
    V, F = icosphere(3)
    V = V * scale
    above = V[F].mean(axis=1)[:, 2] > 0
    labels = (np.where(above, 0, -1) if "balloon" in speed else above).astype(np.int32)
    out = _segrefine.refine(V, F, labels, scheme=scheme, **speed)
    report = out["report"]
    assert report["converged"], report["reason"]
    assert all(np.isfinite(c["points"]).all() for c in out["curves"])
    if "balloon" in speed:
        assert report["time_step"] * speed["balloon"] <= 0.1 * report["mean_edge_length"] * (1 + 1e-12)
        assert np.all(out["face_labels"] == 0), "the balloon took the whole sphere"
    else:
        assert np.mean(out["face_labels"] != labels) < 0.02
