# SPDX-License-Identifier: GPL-3.0-or-later
import json
import os
import shutil
import subprocess
import sys

import bpy
import pytest
from test_refine_native import blender_command


def test_register_unregister_twice(addon):
    addon.unregister()  # the session fixture registered it
    try:
        for _ in range(2):
            addon.register()
            assert hasattr(bpy.types.Scene, "segrefine")
            assert hasattr(bpy.ops.segrefine, "refine")
            assert "SEGREFINE_PT_main" in dir(bpy.types)
            addon.unregister()
            assert not hasattr(bpy.types.Scene, "segrefine")
            assert "SEGREFINE_PT_main" not in dir(bpy.types)
    finally:
        addon.register()
    assert bpy.app.version >= (3, 4, 0)


def test_compiled_module_imports_from_package(addon):
    native = addon.native.get()
    assert native.python_version.startswith("%d.%d" % sys.version_info[:2])


def test_wrong_python_message_names_both_versions(addon, tmp_path):
    (tmp_path / "_segrefine.cpython-39-x86_64-linux-gnu.so").write_bytes(b"")
    message = addon.native.load_error_message(str(tmp_path))
    running = "%d.%d" % sys.version_info[:2]
    assert "built for Python 3.9" in message and "runs Python %s" % running in message
    assert "missing" in addon.native.load_error_message(str(tmp_path / "nowhere"))


def test_operators_in_search_and_poll_messages(scene):
    assert bpy.ops.segrefine.refine.poll() is False  # empty scene: nothing selected
    assert bpy.ops.segrefine.auto_segment.get_rna_type().name == "Auto-segment"


PROPERTY_TYPES = {"bool": 'BOOLEAN', "int": 'INT', "float": 'FLOAT', "str": 'ENUM'}


def test_panel_options_are_the_core_options(addon, scene):
    """Each refine option's setting has the type, default and values of the compiled module's options_schema() (the
    defaults also as refine_defaults() gives them), not the add-on's."""
    module = addon.native.get()
    core = module.refine_defaults()
    schema = {option["name"]: option for option in module.options_schema()}
    settings = scene.segrefine
    for name in addon.options.PANEL_OPTIONS:
        prop, option = settings.bl_rna.properties[name], schema[name]
        assert prop.type == PROPERTY_TYPES[option["type"]], name
        value = getattr(settings, name)
        if option["type"] == "str":
            assert [item.identifier for item in prop.enum_items] == [
                value.upper() for value in option["allowed"] if value not in addon.options.NOT_OFFERED.get(name, ())]
            value = value.lower()
        assert same(value, core[name]) and core[name] == option["default"], name


def test_panel_limits_are_the_core_limits(addon, scene):
    """The panel's hard limits are the core's (its options_schema()), reaching down to an automatic value below the
    minimum (max_steps: -1); unbounded, they are Blender's widest."""
    schema = {option["name"]: option for option in addon.native.get().options_schema()}
    for name in addon.options.PANEL_OPTIONS:
        option, prop = schema[name], scene.segrefine.bl_rna.properties[name]
        if option["type"] not in ("int", "float"):
            continue
        assert option["min_inclusive"] is not False and option["max_inclusive"] is not False, name
        low, high = option["min"], option["max"]
        if low is not None and option["automatic"] is not None:
            low = min(low, option["automatic"])
        assert prop.hard_min == low if low is not None else prop.hard_min <= -2 ** 31, name
        assert prop.hard_max == high if high is not None else prop.hard_max >= 2 ** 31 - 1, name
    assert scene.segrefine.bl_rna.properties["max_steps"].hard_min == -1


REGISTER_WITHOUT_MODULE = """
import json, sys
sys.path.insert(0, sys.argv[-1])
import bpy, segrefine
segrefine.register()
settings = bpy.context.scene.segrefine
print("DEFAULTS", json.dumps({name: getattr(settings, name) for name in segrefine.options.PANEL_OPTIONS}))
print("MESSAGE", segrefine.native.describe())
"""


def test_panel_registers_without_the_compiled_module(addon, tmp_path):
    """With the module missing, the options come from options_schema.json: the panel registers with the core's
    defaults and says why the module did not load."""
    shutil.copytree(os.path.dirname(addon.__file__), tmp_path / "segrefine",
                    ignore=shutil.ignore_patterns("_segrefine*.so", "__pycache__"))
    done = subprocess.run(blender_command("--python-exit-code", "1", "--python-expr", REGISTER_WITHOUT_MODULE, "--",
                                          str(tmp_path)), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    lines = dict(line.split(" ", 1) for line in done.stdout.splitlines() if line.startswith(("DEFAULTS ", "MESSAGE ")))
    core = addon.native.get().refine_defaults()
    for name, value in json.loads(lines["DEFAULTS"]).items():
        assert same(value.lower() if isinstance(value, str) else value, core[name]), name
    assert "compiled module _segrefine is missing" in lines["MESSAGE"]


def same(value, default):
    """A setting's value is the core's default (Blender keeps floats in single precision)."""
    return value == (pytest.approx(default, rel=1e-6) if isinstance(default, float) else default)
