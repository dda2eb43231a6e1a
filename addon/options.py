# SPDX-License-Identifier: GPL-3.0-or-later
"""The refine options the add-on offers, as the core defines them: their types, defaults, limits, automatic values
and spellings come from the compiled module's `options_schema()`. The add-on decides only which options it shows
(PANEL_OPTIONS) and which values it cannot supply (NOT_OFFERED).

When the compiled module does not load, the panel must still register and say why: the schema then comes from
options_schema.json beside this file, which the build writes from the module when it stages the add-on
(CMakeLists.txt, addon_stage: `python -m segrefine.options`). Nothing here imports bpy.
"""
import functools
import json
import math
import os

import numpy as np

from . import native

# The refine options the panel, its command line and refine_mesh offer, in the panel's order.
PANEL_OPTIONS = ("criterion", "scheme", "band_rings", "reinit_interval", "max_steps", "gamma", "balloon",
                 "keep_segments", "vanishing_depth")
# The custom criterion needs a per-vertex indicator, which no setting of the add-on provides.
NOT_OFFERED = {"criterion": ("custom",)}
SCHEMA_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "options_schema.json")


@functools.lru_cache(maxsize=None)
def _schema_file(path):
    with open(path) as stream:
        return json.load(stream)


def schema():
    """{name: option} for every refine option: the compiled module's options_schema(), else the build's copy."""
    try:
        options = native.require("options_schema")()
    except native.NativeModuleError as error:
        try:
            options = _schema_file(SCHEMA_FILE)
        except OSError as missing:
            raise native.NativeModuleError("%s; the options' copy %s is missing too (%s)"
                                           % (error, SCHEMA_FILE, missing.strerror)) from error
    return {option["name"]: option for option in options}


def panel_schema():
    """{name: option} of PANEL_OPTIONS."""
    options = schema()
    return {name: options[name] for name in PANEL_OPTIONS}


def defaults():
    """The core's default of every option in PANEL_OPTIONS."""
    return {name: option["default"] for name, option in panel_schema().items()}


def offered_values(option):
    """The canonical values of a 'str' option that the add-on offers, in the core's order."""
    return [value for value in option["allowed"] if value not in NOT_OFFERED.get(option["name"], ())]


def canonical(option, text):
    """The canonical value of a spelling the core accepts for a 'str' option (any case): "color" is "colour",
    "semi-implicit" "semi_implicit". None when the core does not accept it."""
    text = str(text)
    spelling = next((s for s in option["spellings"] if s.lower() == text.lower()), None)
    return None if spelling is None else option["canonical"][spelling]


def property_limits(option):
    """Keyword limits (min, max) for a Blender property of a numeric option: every value they admit is one the core
    accepts, the automatic value included (max_steps: -1). Blender has no open float limits: an open bound becomes a
    closed one, and validate_options rejects the bound itself."""
    limits = {}
    for key, towards in (("min", 1), ("max", -1)):
        bound = option[key]
        if bound is None:
            continue
        if option["type"] == "int":
            bound = math.ceil(bound) if towards > 0 else math.floor(bound)
            if not option[key + "_inclusive"] and bound == option[key]:
                bound += towards
        automatic = option["automatic"]
        if automatic is not None and (automatic - bound) * towards < 0:
            bound = automatic
        limits[key] = bound
    return limits


def within_limits(option, value):
    """Whether a number lies within the option's limits (or is its automatic value), as the core's validate()."""
    if option["automatic"] is not None and value == option["automatic"]:
        return True
    if not math.isfinite(value):
        return False
    low, high = option["min"], option["max"]
    if low is not None and not (value >= low if option["min_inclusive"] else value > low):
        return False
    return high is None or (value <= high if option["max_inclusive"] else value < high)


def _checked(option, value):
    """`value` as option's type and spelling, or ValueError; range messages are the core's."""
    name, kind = option["name"], option["type"]
    if kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError("option %s must be true or false, not %r" % (name, value))
        return bool(value)
    if kind == "str":
        spelling = canonical(option, value) if isinstance(value, str) else None
        allowed = offered_values(option)
        if spelling not in allowed:
            raise ValueError("%s must be one of %s, not %r" % (name, "|".join(allowed), value))
        return spelling
    if isinstance(value, bool) or not isinstance(value, (int, np.integer) if kind == "int"
                                                 else (int, float, np.integer, np.floating)):
        raise ValueError("option %s must be %s, not %r" % (name, "an integer" if kind == "int" else "a number",
                                                          value))
    value = int(value) if kind == "int" else float(value)
    if not within_limits(option, value):
        raise ValueError("%s must %s" % (name, option["requirement"]))
    return value


def validate_options(options):
    """A complete, checked copy of `options` (PANEL_OPTIONS only; the others keep the core's defaults): unknown
    names, wrong types, values out of the core's limits and values the add-on does not offer raise ValueError.

    The core checks again when it refines; checking here names the problem before any mesh is read, and also with
    the add-on's test stand-in for the core."""
    known = panel_schema()
    checked = {name: option["default"] for name, option in known.items()}
    for name, value in (options or {}).items():
        if name not in known:
            raise ValueError("unknown option %r (known: %s)" % (name, ", ".join(known)))
        checked[name] = _checked(known[name], value)
    return checked


def write_schema_file(path=SCHEMA_FILE):
    """Write the compiled module's options_schema() to `path`: the schema when the module does not load."""
    with open(path, "w") as stream:
        json.dump(native.require("options_schema")(), stream, indent=1)
        stream.write("\n")


if __name__ == "__main__":
    write_schema_file()
