# SPDX-License-Identifier: GPL-3.0-or-later
"""The panel's settings: pickers that list usable attributes only, nothing animatable, Automatic as a checkbox."""
import bpy
from helpers import grid_object, set_face_int_attribute


def test_attribute_pickers_list_usable_attributes_only(addon, scene):
    grid = grid_object()
    set_face_int_attribute(grid, "parts", [0] * len(grid.data.polygons))
    set_face_int_attribute(grid, "region", [False] * len(grid.data.polygons), 'BOOLEAN')
    grid.data.attributes.new("weights", 'FLOAT', 'FACE')
    grid.data.attributes.new("point_ids", 'INT', 'POINT')
    grid.data.attributes.new(".hidden_ids", 'INT', 'FACE')
    grid.data.polygons.foreach_set("use_smooth", [True] * len(grid.data.polygons))  # 4.0+: 'sharp_face'
    grid.data.polygons.foreach_set("material_index", [0] * len(grid.data.polygons))  # 4.0+: 'material_index'

    grid.data.color_attributes.new("Col", 'BYTE_COLOR', 'CORNER')
    grid.data.color_attributes.new("paint", 'FLOAT_COLOR', 'POINT')
    grid.data.attributes.new("face_colour", 'FLOAT_COLOR', 'FACE')
    settings = scene.segrefine
    faces = [name for name, _ in addon.properties.usable_face_attributes(settings, bpy.context, "")]
    assert sorted(faces) == ["parts", "region"]
    assert [name for name, _ in addon.properties.usable_face_attributes(settings, bpy.context, "reg")] == ["region"]
    colours = [name for name, _ in addon.properties.usable_colour_attributes(settings, bpy.context, "")]
    assert sorted(colours) == ["Col", "paint"]


def test_no_setting_is_animatable(addon, scene):
    for prop in scene.segrefine.bl_rna.properties:
        if prop.identifier != "rna_type":
            assert not prop.is_animatable, prop.identifier


def test_automatic_is_a_checkbox_derived_from_the_value(addon, scene):
    settings = scene.segrefine
    assert settings.gamma == 0.0 and settings.gamma_automatic
    assert settings.max_steps == -1 and settings.max_steps_automatic
    settings.max_steps_automatic = False
    assert settings.max_steps > 0
    settings.max_steps = -1  # a script sets the value alone
    assert settings.max_steps_automatic
    settings.gamma = 2.5
    assert not settings.gamma_automatic
