# SPDX-License-Identifier: GPL-3.0-or-later
"""Fixtures for the Blender tier: the staged add-on on sys.path and registered, a clean scene per test."""
import importlib
import os
import sys

import bpy
import pytest

sys.path.insert(0, os.environ.get("SEGREFINE_ADDON_PATH", os.path.join(os.path.dirname(__file__), "..", "..",
                                                                       "build", "addon")))
sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session")
def addon():
    module = importlib.import_module("segrefine")
    module.register()
    yield module
    module.unregister()


@pytest.fixture
def scene(addon):
    """An empty scene (factory settings), the add-on registered, the real compiled module in use."""
    bpy.ops.wm.read_homefile(use_empty=True)
    addon.native.set_module(None)
    yield bpy.context.scene
    addon.native.set_module(None)


@pytest.fixture
def fake(addon, scene):
    """The stand-in core (fake_native.py) in place of the compiled one."""
    import fake_native
    fake_native.calls.clear()
    addon.native.set_module(fake_native)
    yield fake_native
    addon.native.set_module(None)
