"""One options contract: docs/options.md, the module's refine_defaults(), the command line's --help and the add-on's
option table agree, and refine() rejects unknown keywords and wrong types with ValueError naming the option."""
import re
import types
from pathlib import Path

import numpy as np
import pytest

import _segrefine
from meshes import grid
from test_cli import run

REPO = Path(__file__).resolve().parents[2]
DASH = "—"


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


def documented_options():
    """Rows of docs/options.md's option table: {python keyword: (cli flag, add-on property, default text)}."""
    text = (REPO / "docs" / "options.md").read_text()
    table = text.split("| Python keyword | CLI flag | Add-on property | Default | Meaning |")[1].split("\n\n")[0]
    rows = {}
    for line in table.strip().splitlines()[1:]:
        cells = [cell.strip().strip("`") for cell in line.strip().strip("|").split("|")]
        rows[cells[0]] = (cells[1], cells[2], cells[3])
    return rows


def help_lines(command):
    """{flag: help text} of `segrefine <command> --help`."""
    result = run(command, "--help")
    assert result.returncode == 0, result
    lines = {}
    for line in result.stdout.splitlines():
        match = re.match(r"\s+(--[a-z-]+)\s*(.*)", line)
        if match:
            lines[match.group(1)] = match.group(2)
    return lines


def cli_default(value):
    """A default as --help prints it (C++ ostream formatting, enum values with dashes)."""
    if isinstance(value, str):
        return value.replace("_", "-") + " (default)"
    return "default %g" % value


def test_every_option_is_documented_with_the_module_default(pipeline):
    defaults = _segrefine.refine_defaults()
    rows = documented_options()
    assert list(rows) == list(defaults), "docs/options.md lists other options than refine_defaults()"
    for name, (_, _, default) in rows.items():
        assert default == repr(defaults[name]), "docs/options.md: %s defaults to %r" % (name, defaults[name])
    assert {name for name, (_, prop, _) in rows.items() if prop != DASH} == set(pipeline.OPTION_SPECS)


@pytest.mark.parametrize("command", ["refine", "cut"])
def test_help_prints_the_core_defaults(command):
    defaults = _segrefine.refine_defaults()
    lines = help_lines(command)
    for name, (flag, _, _) in documented_options().items():
        if flag == DASH:
            continue
        assert flag in lines, "%s --help has no %s" % (command, flag)
        value = defaults[name]
        if isinstance(value, bool):
            assert value is False, "%s: a flag can only switch on" % flag
        elif value is None or value == 0 and name in ("gamma", "time_step"):
            assert "automatic" in lines[flag], (flag, lines[flag])
        else:
            assert cli_default(value) in lines[flag], (flag, lines[flag])
