# SPDX-License-Identifier: GPL-3.0-or-later
"""The colour criterion through the add-on with the compiled core: needs refine() with vertex_colours /
corner_colours (issue 4)."""
import bpy
import numpy as np
from test_refine_native import sphere  # noqa: F401  (fixture)


def test_colour_criterion_with_point_colours(addon, sphere):
    mesh = sphere.data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    red = co.reshape(-1, 3)[:, 0] > 0.1
    colours = np.where(red[:, None], [0.8, 0.02, 0.02, 1.0], [0.02, 0.1, 0.8, 1.0]).astype(np.float32)
    mesh.color_attributes.new("paint", 'BYTE_COLOR', 'POINT').data.foreach_set("color", colours.ravel())
    settings = bpy.context.scene.segrefine
    settings.criterion, settings.colour_source, settings.colour_attribute = 'COLOUR', 'ATTRIBUTE', "paint"
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
