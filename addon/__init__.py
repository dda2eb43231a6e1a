# SPDX-License-Identifier: GPL-3.0-or-later
"""segrefine: refine mesh segmentations with a geodesic active contour flow (Kaplansky & Tal 2009)."""

bl_info = {
    "name": "segrefine",
    "author": "segrefine developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > segrefine",
    "description": "Refine mesh segmentations: smoother, shorter boundaries along concave creases",
    "category": "Mesh",
}


try:
    import bpy
except ImportError:  # outside Blender: pipeline.py and native.py stay importable (tests without bpy)
    bpy = None

if bpy is not None:
    from . import (  # noqa: F401
        auto_segmentation, colour_input, jobs, label_input, mesh_input, native, operators, outputs, pipeline,
        properties, refine_modal, ui)

    _modules = (properties, operators, ui)
    from . import cut
    _modules += (cut,)
else:
    _modules = ()


def register():
    for module in _modules:
        module.register()


def unregister():
    for module in reversed(_modules):
        module.unregister()
