# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on features that go through the compiled core's keywords: the colour criterion (refine() with vertex_colours
/ corner_colours) and keep_segments."""
import bpy
import numpy as np
from test_refine_native import sphere  # noqa: F401  (fixture)


def test_colour_criterion_with_point_colours(addon, sphere):  # noqa: F811 (the fixture)
    mesh = sphere.data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    red = co.reshape(-1, 3)[:, 0] > 0.1
    colours = np.where(red[:, None], [0.8, 0.02, 0.02, 1.0], [0.02, 0.1, 0.8, 1.0]).astype(np.float32)
    mesh.color_attributes.new("paint", 'BYTE_COLOR', 'POINT').data.foreach_set("color", colours.ravel())
    settings = bpy.context.scene.segrefine
    settings.criterion, settings.colour_source, settings.colour_attribute = 'COLOUR', 'ATTRIBUTE', "paint"
    assert bpy.ops.segrefine.refine() == {'FINISHED'}


def test_every_panel_option_reaches_the_core(addon, sphere):  # noqa: F811 (the fixture)
    settings = bpy.context.scene.segrefine
    settings.scheme, settings.band_rings, settings.reinit_interval, settings.max_steps = 'EXPLICIT', 5, 10, 30
    settings.gamma, settings.balloon, settings.keep_segments = 2.0, 0.1, True
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    settings.criterion = 'CONSTRICTION'
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
