"""Convergence studies of the gradient and divergence operators (paper Section 5.3) through the Python module.
Identities (exactness on planes, invariances, non-orientable surfaces) are in tests/native/test_operators.cpp."""
import numpy as np
import pytest

import _segrefine
import meshes

LEVELS = [8, 16, 32, 64]  # quads per side; bench/operator_accuracy.py goes finer


def study(surface, kind):
    """(h, mean error ours, mean error P1 baseline) per level."""
    rows = []
    for n in LEVELS:
        h, ours, baseline, _ = meshes.gradient_study_level(_segrefine.gradient_operator, surface, kind, n)
        rows.append((h, ours.mean(), baseline.mean()))
    return np.array(rows)


@pytest.mark.parametrize("kind", ["regular", "irregular"])
@pytest.mark.parametrize("surface", ["sphere_cap", "tanh"])
def test_gradient_converges_at_least_linearly(surface, kind):
    h, ours, baseline = study(surface, kind).T
    # The paper claims order >= 1; the quadratic fits measure about 2 here (bench: docs/benchmarks.md).
    assert meshes.convergence_order(h, ours) >= 0.9
    assert np.all(np.diff(ours) < 0)
    # The paper's claim "more accurate than DEC" at the finest level (coarse exceptions: docs/benchmarks.md).
    assert ours[-1] < baseline[-1]


def test_p1_baseline_is_exact_for_linear_functions():
    V, F = meshes.irregular_grid(6, np.random.default_rng(0))
    V = V @ np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))[0].T
    a = np.array([0.3, -1.2, 0.8])
    normal = np.cross(V[F[0, 1]] - V[F[0, 0]], V[F[0, 2]] - V[F[0, 0]])
    normal /= np.linalg.norm(normal)
    expected = a - a.dot(normal) * normal
    np.testing.assert_allclose(meshes.p1_vertex_gradient(V, F, V @ a), np.tile(expected, (len(V), 1)), atol=1e-12)


def test_operator_layout_rows_x0_y0_z0():
    V, F = meshes.grid(5)
    V = V @ np.array([[1, 0, 0], [0, 0.6, 0.8], [0, -0.8, 0.6]])  # tilt the plane about the x axis
    G, D = _segrefine.gradient_operator(V, F), _segrefine.divergence_operator(V, F)
    assert G.shape == (3 * len(V), len(V)) and D.shape == (len(V), 3 * len(V))
    a = np.array([2.0, 0.0, 0.0])  # along the plane: the gradient of 2x is (2, 0, 0) at every vertex
    np.testing.assert_allclose(meshes.apply_gradient(G, V @ a), np.tile(a, (len(V), 1)), atol=1e-10)
    np.testing.assert_allclose(D @ G @ (V @ a), 0, atol=1e-9)


def test_sphere_divergence_converges():
    """On the unit sphere X = e_z - z p (= grad z) has divergence -2z, so W_div X and W_div W_grad z -> -2z.
    The error is first order at the valence-5 vertices (max) and faster on average."""
    h, mean_div, max_div, mean_lap = [], [], [], []
    for level in [2, 3, 4, 5]:
        V, F = meshes.icosphere(level)
        G, D = _segrefine.gradient_operator(V, F), _segrefine.divergence_operator(V, F)
        z = V[:, 2]
        X = np.array([0.0, 0.0, 1.0]) - z[:, None] * V
        div_error = np.abs(D @ X.ravel() + 2 * z)
        h.append(meshes.mean_edge_length(V, F))
        mean_div.append(div_error.mean())
        max_div.append(div_error.max())
        mean_lap.append(np.abs(D @ (G @ z) + 2 * z).mean())
    assert meshes.convergence_order(h, mean_div) >= 0.9
    assert meshes.convergence_order(h[1:], max_div[1:]) >= 0.9
    assert meshes.convergence_order(h, mean_lap) >= 0.9
    assert max_div[-1] < 3e-3
