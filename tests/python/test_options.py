"""One options contract: refine() takes its defaults from RefineOptions (refine_defaults()) and rejects unknown
keywords and wrong types with ValueError naming the option; the add-on's option table takes the same defaults."""
import types

import numpy as np
import pytest

import _segrefine
from meshes import grid


def test_refine_defaults_are_the_keywords_refine_uses():
    V, F = grid(8)
    labels = (V[F].mean(axis=1)[:, 0] < 0.5).astype(np.int32)
    explicit = _segrefine.refine(V, F, labels, **_segrefine.refine_defaults())
    implicit = _segrefine.refine(V, F, labels)
    np.testing.assert_array_equal(explicit["face_labels"], implicit["face_labels"])
    assert explicit["report"]["steps"] == implicit["report"]["steps"]
    assert "band_rings=5" in _segrefine.refine.__doc__  # the generated keyword list


@pytest.mark.parametrize("kwargs, message", [
    (dict(band_ring=5), r"refine\(\) has no option 'band_ring' \(its options: criterion, scheme"),
    (dict(band_rings=5.5), "band_rings must be an integer, got float 5.5"),
    (dict(band_rings=True), "band_rings must be an integer, got bool True"),
    (dict(gamma="high"), "gamma must be a number, got str 'high'"),
    (dict(keep_segments=1), "keep_segments must be True or False, got int 1"),
    (dict(criterion=3), "criterion must be a string, got int 3"),
    (dict(colour_measure="rgb"), "colour_measure must be 'hue' or 'lab', got 'rgb'"),
    (dict(fidelity="auto"), "fidelity must be a number"),
])
def test_unknown_keywords_and_wrong_types_raise_value_error(kwargs, message):
    V, F = grid(4)
    labels = (V[F].mean(axis=1)[:, 0] < 0.5).astype(np.int32)
    with pytest.raises(ValueError, match=message):
        _segrefine.refine(V, F, labels, **kwargs)


def test_numbers_convert_as_before():
    V, F = grid(8)
    labels = (V[F].mean(axis=1)[:, 0] < 0.5).astype(np.int32)
    out = _segrefine.refine(V, F, labels, band_rings=np.int64(5), gamma=1, balloon=np.float32(0), max_steps=3,
                            keep_segments=np.bool_(True), scheme="semi-implicit", fidelity=None)
    assert out["report"]["max_steps"] == 3


@pytest.fixture
def pipeline():
    """The staged add-on's pipeline.py (it imports no bpy) on this module: a second copy of the compiled module,
    the add-on's own, would take over the translation of Cancelled for every copy."""
    from segrefine import native, pipeline
    native.set_module(_segrefine)
    yield pipeline
    native.set_module(None)


def test_addon_options_take_the_module_defaults(pipeline):
    defaults = _segrefine.refine_defaults()
    assert pipeline.default_options() == {name: defaults[name] for name in pipeline.OPTION_SPECS}
    # The fallback for a module that does not load, or lacks refine_defaults() as the add-on's test stand-in does,
    # must say the same.
    assert pipeline.DEFAULTS_WITHOUT_CORE == {name: defaults[name] for name in pipeline.OPTION_SPECS}
    pipeline.native.set_module(types.SimpleNamespace(__version__="stand-in"))
    assert pipeline.core_defaults() is None
    assert pipeline.default_options() == {name: defaults[name] for name in pipeline.OPTION_SPECS}
    for name in pipeline.OPTION_SPECS:
        kind, low, high = pipeline.OPTION_SPECS[name]
        assert isinstance(defaults[name], kind)
        if low is not None:
            assert low <= defaults[name] <= high, name
