"""Input validation of the module's entry points: clear ValueErrors, never a crash."""
import numpy as np
import pytest

import _segrefine
import meshes


def square():
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    return V, F


@pytest.mark.parametrize("entry", [_segrefine.gradient_operator, _segrefine.divergence_operator])
def test_wrong_shapes_and_dtypes(entry):
    V, F = square()
    with pytest.raises(ValueError, match=r"V must have shape \(n, 3\), got \(4, 2\)"):
        entry(V[:, :2], F)
    with pytest.raises(ValueError, match="V must be float64, got float32"):
        entry(V.astype(np.float32), F)
    with pytest.raises(ValueError, match="F must be int32 or int64, got float64"):
        entry(V, F.astype(np.float64))
    with pytest.raises(ValueError, match=r"F must have shape \(n, 3\)"):
        entry(V, F.ravel())


def test_geometry_errors_name_the_element():
    V, F = square()
    bad = V.copy()
    bad[2, 0] = np.inf
    with pytest.raises(ValueError, match="vertex 2 has a non-finite coordinate"):
        _segrefine.gradient_operator(bad, F)
    with pytest.raises(ValueError, match="face 1 refers to vertex 7"):
        _segrefine.gradient_operator(V, np.array([[0, 1, 2], [0, 2, 7]], dtype=np.int64))
    with pytest.raises(ValueError, match="mesh has no faces"):
        _segrefine.gradient_operator(V, np.zeros((0, 3), dtype=np.int32))


def test_int64_faces_accepted_and_inputs_untouched():
    V, F = square()
    V0, F0 = V.copy(), F.astype(np.int64)
    G = _segrefine.gradient_operator(V, F0)
    assert G.shape == (12, 4)
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F0, F)


def test_a_fan_too_thin_to_fit_is_refused_with_a_reason():
    # Next to the centre of a fan of n faces a rim vertex's neighbours lie within 2 pi / n of a line through it, and
    # the fits' condition grows with n: from about 76000 faces no quadratic or plane meets the bound (74000 fit).
    # 160000 is twice past it.
    V, F, labels = meshes.fan(160000)
    with pytest.raises(ValueError, match="no well-conditioned local fit .*fan of very thin triangles; remesh there"):
        _segrefine.refine(V, F, labels)
