"""One options contract: docs/options.md, the module's refine_defaults(), the command line's --help and the add-on's
options (addon/options.py, read from the module's options_schema() or the build's copy of it) agree, and refine()
rejects unknown keywords and wrong types with ValueError naming the option."""
import json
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
def addon_options():
    """The staged add-on's options.py (it imports no bpy) on this module: a second copy of the compiled module,
    the add-on's own, would take over the translation of Cancelled for every copy."""
    from segrefine import native, options
    native.set_module(_segrefine)
    yield options
    native.set_module(None)


def test_addon_schema_file_is_the_module_schema(addon_options):
    """The copy the build writes beside the staged module, read when the module does not load."""
    assert json.loads(Path(addon_options.SCHEMA_FILE).read_text()) == _segrefine.options_schema()
    addon_options.native.set_module(types.SimpleNamespace(__version__="stand-in"))  # no options_schema()
    assert list(addon_options.schema().values()) == _segrefine.options_schema()


def test_addon_options_are_the_module_options(addon_options):
    defaults = _segrefine.refine_defaults()
    assert set(addon_options.PANEL_OPTIONS) <= set(defaults)
    assert addon_options.defaults() == {name: defaults[name] for name in addon_options.PANEL_OPTIONS}
    checked = addon_options.validate_options({})
    assert checked == addon_options.defaults() and all(type(checked[n]) is type(defaults[n]) for n in checked)
    criterion = addon_options.schema()["criterion"]
    assert addon_options.offered_values(criterion) == [v for v in criterion["allowed"] if v != "custom"]
    with pytest.raises(ValueError, match="criterion must be one of concavity|colour|constriction, not 'custom'"):
        addon_options.validate_options({"criterion": "custom"})


def core_message(**options):
    """refine()'s ValueError message for `options` on a small mesh, or None when it refines."""
    V, F = grid(4)
    labels = (V[F].mean(axis=1)[:, 0] < 0.5).astype(np.int32)
    try:
        _segrefine.refine(V, F, labels, **options)
    except ValueError as error:
        return str(error)
    return None


def test_addon_limits_are_the_core_limits_with_its_messages(addon_options):
    """The property limits admit exactly what the core accepts; beyond them the add-on says what refine() says."""
    for name, option in addon_options.panel_schema().items():
        if option["type"] not in ("int", "float"):
            continue
        limits = addon_options.property_limits(option)
        step = 1 if option["type"] == "int" else 1e-9
        assert set(limits) == {key for key in ("min", "max") if option[key] is not None}, name
        for key, value in limits.items():
            outside = value - step if key == "min" else value + step
            assert addon_options.validate_options({name: value})[name] == value, name
            assert core_message(**{name: value, "max_steps": 0} if name != "max_steps" else {name: 0}) is None
            assert core_message(**{name: outside}) == "%s must %s" % (name, option["requirement"]), name
            with pytest.raises(ValueError) as error:
                addon_options.validate_options({name: outside})
            assert str(error.value) == core_message(**{name: outside}), name
    with pytest.raises(ValueError) as error:
        addon_options.validate_options({"balloon": float("nan")})
    assert str(error.value) == core_message(balloon=float("nan")) == "balloon must be finite"


def outcome(**options):
    """What refine() makes of `options` on a small two-label grid, without and with colours: its labels and report
    figures, or its ValueError message."""
    V, F = grid(8)
    labels = (V[F].mean(axis=1)[:, 0] < 0.5).astype(np.int32)
    colours = np.where((V[:, 0] < 0.4)[:, None], [0.9, 0.1, 0.1], [0.1, 0.1, 0.9])
    results = []
    for inputs in ({}, {"vertex_colours": colours}):
        try:
            out = _segrefine.refine(V, F, labels, max_steps=40, **inputs, **options)
        except ValueError as error:
            results.append(str(error))
            continue
        report = out["report"]
        results.append((out["face_labels"].tolist(), report["steps"], report["time_step"], report["gamma"],
                        report["solver_iterations"], report["energy_after"]))
    return results


def test_addon_spellings_are_the_core_spellings(addon_options):
    """Each spelling the core accepts names, for the add-on, the value refine() takes it for."""
    for name, option in addon_options.panel_schema().items():
        if option["type"] != "str":
            continue
        offered = addon_options.offered_values(option)
        for spelling in option["spellings"]:
            value = addon_options.canonical(option, spelling)
            assert addon_options.canonical(option, spelling.upper()) == value  # the panel's identifiers
            if value not in offered:
                continue
            assert addon_options.validate_options({name: spelling})[name] == value
            results = {other: outcome(**{name: other}) for other in offered}
            assert outcome(**{name: spelling}) == results[value], (name, spelling)
            assert [other for other in offered if results[other] == results[value]] == [value], (name, spelling)
    assert addon_options.canonical(addon_options.schema()["scheme"], "implicit") is None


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


def test_every_option_is_documented_with_the_module_default(addon_options):
    defaults = _segrefine.refine_defaults()
    rows = documented_options()
    assert list(rows) == list(defaults), "docs/options.md lists other options than refine_defaults()"
    for name, (_, _, default) in rows.items():
        assert default == repr(defaults[name]), "docs/options.md: %s defaults to %r" % (name, defaults[name])
    assert {name for name, (_, prop, _) in rows.items() if prop != DASH} == set(addon_options.PANEL_OPTIONS)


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
