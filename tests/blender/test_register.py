import importlib
import os
import sys

import bpy

sys.path.insert(0, os.environ["SEGREFINE_ADDON_PATH"])


def test_register_unregister_twice():
    module = importlib.import_module("segrefine")
    for _ in range(2):
        module.register()
        module.unregister()
    assert bpy.app.version >= (3, 4, 0)


def test_compiled_module_imports_from_package():
    native = importlib.import_module("segrefine._segrefine")
    assert native.python_version.startswith("%d.%d" % sys.version_info[:2])
