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


def register():
    pass


def unregister():
    pass
