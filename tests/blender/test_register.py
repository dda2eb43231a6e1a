# SPDX-License-Identifier: GPL-3.0-or-later
import sys

import bpy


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


def test_panel_defaults_are_the_core_defaults(addon, scene):
    """The PropertyGroup's defaults come from the compiled module's refine_defaults(), not from the add-on."""
    core = addon.native.get().refine_defaults()
    settings = scene.segrefine
    for name in ("band_rings", "reinit_interval", "max_steps", "gamma", "balloon", "keep_segments"):
        assert getattr(settings, name) == core[name], name
    assert settings.criterion.lower() == core["criterion"] and settings.scheme.lower() == core["scheme"]



def test_panel_limits_are_within_the_core_limits(addon, scene):
    """A value the panel accepts is one the core accepts (its options_schema() limits)."""
    schema = {option["name"]: option for option in addon.native.get().options_schema()}
    for name, (kind, low, high) in addon.pipeline.OPTION_SPECS.items():
        if kind is int:
            prop = scene.segrefine.bl_rna.properties[name]
            if schema[name]["automatic"] is not None:  # max_steps: -1 = automatic, else at least the minimum
                assert prop.hard_min == schema[name]["automatic"], name
            else:
                assert prop.hard_min >= schema[name]["min"], name
