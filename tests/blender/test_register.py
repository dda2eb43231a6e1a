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

