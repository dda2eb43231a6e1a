"""The core's options schema is the one definition of the refine options: the module's defaults and limits, the
command line's flags, --help and messages, and the report both fronts write all come from it."""
import json
import math

import numpy as np
import pytest

import _segrefine
from test_cli import dumbbell, run, write_off, write_seg

SCHEMA = _segrefine.options_schema()
TYPES = {"bool": bool, "int": int, "float": float, "str": str}


def help_lines(command):
    """{flag: help text} of `segrefine <command> --help`."""
    result = run(command, "--help")
    assert result.returncode == 0, result
    lines = {}
    for line in result.stdout.splitlines():
        words = line.split(maxsplit=1)
        if words and words[0].startswith("--"):
            lines[words[0]] = line
    return lines


def test_the_defaults_are_the_schema_defaults():
    defaults = _segrefine.refine_defaults()
    assert [o["name"] for o in SCHEMA] == list(defaults)
    for o in SCHEMA:
        assert defaults[o["name"]] == o["default"], o["name"]
        if o["default"] is None:
            assert o["nullable"] and o["automatic"] is None, o["name"]
        else:
            assert type(o["default"]) is TYPES[o["type"]], o["name"]
        if o["type"] == "str":
            assert o["default"] in o["allowed"] and set(o["allowed"]) <= set(o["spellings"]), o["name"]
            assert set(o["canonical"]) == set(o["spellings"]), o["name"]
            assert all(o["canonical"][a] == a for a in o["allowed"]), o["name"]
            assert set(o["canonical"].values()) == set(o["allowed"]), o["name"]


@pytest.mark.parametrize("command", ["refine", "cut"])
def test_help_lists_every_flag_with_its_choices_limits_and_default(command):
    lines = help_lines(command)
    for o in SCHEMA:
        if o["flag"] is None:
            continue
        line = lines[o["flag"]]
        if o["type"] == "str":
            # "...: a (default) | b": every choice the command line takes, dashed; custom needs an indicator, which
            # only Python takes.
            listed = line.rsplit(": ", 1)[1].split(" | ")
            default = o["default"].replace("_", "-") + " (default)"
            assert default in listed, line
            assert {v.replace(" (default)", "") for v in listed} == {
                v.replace("_", "-") for v in o["allowed"] if v != "custom"}, line
        elif o["type"] != "bool":
            assert "must " + o["requirement"] in line, line
            default = "automatic" if o["default"] is None else "%g" % o["default"]
            assert "default " + default in line, line
    assert set(lines) >= {o["flag"] for o in SCHEMA if o["flag"]}


def out_of_range(o):
    """A value just outside the option's limits (or not finite), and None when every value is valid."""
    if o["type"] not in ("int", "float"):
        return None
    if o["min"] is None:
        return math.inf if o["type"] == "float" else None
    below = o["min"] - 1 if o["min_inclusive"] else o["min"]
    if o["automatic"] is not None and below == o["automatic"]:
        below -= 1
    return int(below) if o["type"] == "int" else float(below)


BOUNDED = [o for o in SCHEMA if out_of_range(o) is not None]


@pytest.mark.parametrize("option", BOUNDED, ids=[o["name"] for o in BOUNDED])
def test_values_out_of_range_are_refused_with_the_schema_requirement(option, tmp_path):
    V, F = dumbbell(rings=8, sectors=8)
    labels = (V[F].mean(axis=1)[:, 2] > 2.5).astype(np.int32)
    value = out_of_range(option)
    message = "%s must %s" % (option["name"], option["requirement"])
    with pytest.raises(ValueError) as error:
        _segrefine.refine(V, F, labels, **{option["name"]: value})
    assert str(error.value) == message
    if option["flag"] and math.isfinite(value):  # the command line refuses non-finite numbers as it reads them
        write_off(tmp_path / "m.off", V, F)
        write_seg(tmp_path / "in.seg", labels)
        result = run("refine", tmp_path / "m.off", "--labels", tmp_path / "in.seg", option["flag"], value)
        assert result.returncode == 2
        assert result.stderr == "segrefine refine: %s: %s\n" % (tmp_path / "m.off", message)


def test_the_limits_accept_their_bounds_and_the_automatic_value():
    V, F = dumbbell(rings=8, sectors=8)
    labels = (V[F].mean(axis=1)[:, 2] > 2.5).astype(np.int32)
    for o in BOUNDED:
        for value in {o["min"], o["max"], o["automatic"]} - {None}:
            if (value == o["min"] and not o["min_inclusive"]) or (value == o["max"] and not o["max_inclusive"]):
                continue
            _segrefine.refine(V, F, labels, **{"max_steps": 0, o["name"]: TYPES[o["type"]](value)})


def test_the_cli_report_is_the_module_report(tmp_path):
    """One serialisation: the --report file and refine()['report'] hold the same keys and values but the CPU
    seconds, for the same mesh (as the CLI reads it), labels and options."""
    V, F = dumbbell()
    write_off(tmp_path / "m.off", V, F)
    V, F = _segrefine.read_mesh(tmp_path / "m.off")
    labels = (V[F].mean(axis=1)[:, 2] > 3.2).astype(np.int32)
    write_seg(tmp_path / "in.seg", labels)
    result = run("refine", tmp_path / "m.off", "--labels", tmp_path / "in.seg", "--report", tmp_path / "r.json",
                 "--criterion", "constriction", "--max-steps", 400, "--scheme", "semi-implicit")
    assert result.returncode == 0, result.stderr
    written = json.loads((tmp_path / "r.json").read_text())
    returned = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=400,
                                 scheme="semi_implicit")["report"]
    assert set(written["seconds"]) == set(returned["seconds"])
    del written["seconds"], returned["seconds"]
    assert written == returned
    assert len(returned["energy_history"]) > 1 and all(isinstance(J, float) for J in returned["energy_history"])
    assert {"junctions", "fit_kinds", "events", "search"} <= set(returned)
