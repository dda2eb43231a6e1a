# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's outputs and its all-or-nothing behaviour, with the stand-in core (fake_native.py) so that they are
tested independently of the flow. test_refine_native.py repeats the essentials with the compiled core."""
import bpy
import numpy as np
import pytest
from helpers import grid_object, polygon_centres, set_face_int_attribute, snapshot, sphere_object
from mathutils import Euler, Matrix, Vector

THREE_PARTS = ("ATTRIBUTE", "parts")


@pytest.fixture
def grid(scene):
    obj = grid_object(segments=8)
    centres = polygon_centres(obj)
    labels = np.where(centres[:, 0] < -0.3, 0, np.where(centres[:, 1] < 0.2, 1, 2)).astype(np.int32)
    set_face_int_attribute(obj, "parts", labels)
    scene.segrefine.segmentation_source = 'ATTRIBUTE'
    scene.segrefine.attribute_name = "parts"
    return obj


def move_and_rotate(obj):
    obj.matrix_world = Matrix.Translation(Vector((3.0, -2.0, 1.5))) @ Euler((0.4, -0.7, 1.1)).to_matrix().to_4x4() \
        @ Matrix.Diagonal((1.5, 1.5, 1.5, 1.0))
    bpy.context.view_layer.update()


def surface_distance(obj, world_points):
    """World-space distance of each point to the mesh `obj` (its base mesh, transformed)."""
    inverse = obj.matrix_world.inverted()
    distances = []
    for point in world_points:
        found, location, _, _ = obj.closest_point_on_mesh(inverse @ Vector(point))
        assert found
        distances.append((obj.matrix_world @ location - Vector(point)).length)
    return np.array(distances)


def outputs_of(addon, obj):
    return addon.outputs.find_outputs(obj)


def test_outputs_on_surface_after_moving_and_rotating(addon, fake, grid):
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    curves, groups, attribute = outputs_of(addon, grid)
    assert len(curves) == 1 and curves[0].type == 'CURVE' and curves[0].parent == grid
    curve_object = curves[0]
    assert curve_object.name == "Grid_segrefine" and curve_object.data.bevel_depth > 0
    assert [m.name for m in curve_object.data.materials] == ["Grid_segrefine"]
    assert all(spline.type == 'POLY' for spline in curve_object.data.splines)
    assert len(curve_object.data.splines) == 8 + 5  # the stand-in: one curve per boundary edge (x = -1/4, y = 1/4)
    before = addon.outputs.world_points(curve_object)
    assert surface_distance(grid, before).max() < 1e-5
    move_and_rotate(grid)
    after = addon.outputs.world_points(curve_object)
    assert np.abs(after - before).max() > 0.5  # the curves followed the object
    assert surface_distance(grid, after).max() < 1e-5


def test_vertex_groups_and_face_attribute_match_labels(addon, fake, grid):
    bpy.ops.segrefine.refine()
    _, groups, attribute = outputs_of(addon, grid)
    labels = np.empty(len(grid.data.polygons), np.int32)
    attribute.data.foreach_get("value", labels)
    expected = np.empty(len(grid.data.polygons), np.int32)
    grid.data.attributes["parts"].data.foreach_get("value", expected)
    assert attribute.domain == 'FACE' and attribute.data_type == 'INT'
    assert labels.tolist() == expected.tolist()  # the stand-in keeps the labels
    assert sorted(group.name for group in groups) == ["segrefine_0", "segrefine_1", "segrefine_2"]
    vertex_labels = {}
    for vertex in grid.data.vertices:
        names = [grid.vertex_groups[element.group].name for element in vertex.groups]
        assert len(names) == 1
        vertex_labels[vertex.index] = int(names[0].split("_")[1])
    # Each vertex is in the group of a polygon that uses it.
    users = {}
    for polygon in grid.data.polygons:
        for vertex in polygon.vertices:
            users.setdefault(vertex, set()).add(int(labels[polygon.index]))
    assert all(vertex_labels[vertex] in found for vertex, found in users.items())
    assert set(vertex_labels.values()) == {0, 1, 2}


def test_second_run_replaces_first(addon, fake, grid):
    bpy.ops.segrefine.refine()
    first = snapshot()
    bpy.ops.segrefine.refine()
    assert snapshot() == first
    assert sum(obj.name.startswith("Grid_segrefine") for obj in bpy.data.objects) == 1
    assert len(bpy.data.curves) == 1 and len(bpy.data.materials) == 1


def test_nothing_else_changes(addon, fake, grid):
    other = grid_object("Other", segments=2)
    other.select_set(False)
    grid.select_set(True)
    bpy.context.view_layer.objects.active = grid
    grid.vertex_groups.new(name="mine")
    grid.vertex_groups.active_index = 0
    before = snapshot()
    bpy.ops.segrefine.refine()
    after = snapshot()
    assert after["active"] == before["active"] and after["object Other"] == before["object Other"]
    assert after["objects"] == sorted(before["objects"] + ["Grid_segrefine"])
    assert after["object Grid"][3][0] == "mine" and after["object Grid"][4] == 0
    assert after["mesh Grid"][1:] == before["mesh Grid"][1:]
    assert set(after["mesh Grid"][0]) == set(before["mesh Grid"][0]) | {"segrefine_labels"}
    assert not bpy.data.objects["Grid_segrefine"].select_get() and other.name == "Other"


@pytest.mark.parametrize("failure", ["bad source", "single segment", "core error", "cancel", "missing module"])
def test_failing_run_leaves_scene_unchanged_and_reports(addon, fake, grid, capfd, failure, monkeypatch):
    bpy.ops.segrefine.refine()  # earlier outputs must survive a failing run as well
    before = snapshot()
    if failure == "bad source":
        bpy.context.scene.segrefine.attribute_name = "missing"
        reason = "no attribute 'missing'"
    elif failure == "single segment":
        set_face_int_attribute(grid, "one", np.zeros(len(grid.data.polygons), np.int32))
        bpy.context.scene.segrefine.attribute_name = "one"
        before = snapshot()
        reason = "single segment"
    elif failure == "core error":
        monkeypatch.setattr(fake, "refine", lambda *a, **k: (_ for _ in ()).throw(ValueError("vertex 3 is bad")))
        reason = "vertex 3 is bad"
    elif failure == "cancel":
        original = fake.refine
        monkeypatch.setattr(fake, "refine", lambda *a, **k: original(*a, **dict(k, progress=lambda f, c: False)))
        reason = "cancelled"
    else:
        addon.native.set_module(None)
        monkeypatch.setattr(addon.native, "_module", None)
        monkeypatch.setattr(addon.native.importlib, "import_module",
                            lambda *a: (_ for _ in ()).throw(ImportError("no such file")))
        reason = "compiled module"
    capfd.readouterr()
    if failure == "cancel":  # a warning, not an error
        assert bpy.ops.segrefine.refine() == {'CANCELLED'}
        output = capfd.readouterr()
        assert reason in output.out + output.err
    else:  # bpy.ops turns the operator's error report into RuntimeError
        with pytest.raises(RuntimeError, match=reason):
            bpy.ops.segrefine.refine()
    assert snapshot() == before


def test_progress_lines_in_background(addon, fake, grid, capfd):
    bpy.ops.segrefine.refine()
    out = capfd.readouterr().out
    assert "segrefine: Grid   0%" in out and "segrefine: Grid  90%" in out and "Grid: converged in 10 steps" in out


def test_every_selected_object_gets_its_own_outputs(addon, fake, grid):
    second = grid_object("Second", segments=4)
    set_face_int_attribute(second, "parts", (polygon_centres(second)[:, 1] > 0).astype(np.int32))
    grid.select_set(True)
    second.select_set(True)
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    for obj, groups in ((grid, 3), (second, 2)):
        curves, vertex_groups, attribute = outputs_of(addon, obj)
        assert len(curves) == 1 and curves[0].parent == obj and len(vertex_groups) == groups
        assert attribute is not None
    # One object with bad input: nobody gets outputs.
    third = grid_object("Third", segments=2)
    third.select_set(True)
    before = snapshot()
    with pytest.raises(RuntimeError, match="Third: mesh 'Third' has no attribute 'parts'"):
        bpy.ops.segrefine.refine()
    assert snapshot() == before


def test_named_objects_and_edit_mode_selection(addon, fake, grid):
    bpy.context.scene.segrefine.segmentation_source = 'SELECTION'
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='DESELECT')
    bpy.ops.object.mode_set(mode='OBJECT')
    grid.data.polygons.foreach_set("select", polygon_centres(grid)[:, 0] > 0)
    bpy.ops.object.mode_set(mode='EDIT')
    assert bpy.ops.segrefine.refine(objects="Grid") == {'FINISHED'}
    assert bpy.context.mode == 'EDIT_MESH'
    bpy.ops.object.mode_set(mode='OBJECT')
    _, groups, attribute = outputs_of(addon, grid)
    assert sorted(group.name for group in groups) == ["segrefine_0", "segrefine_1"] and attribute is not None


def test_colour_criterion_passes_srgb_colours(addon, fake, grid):
    attribute = grid.data.color_attributes.new("paint", 'FLOAT_COLOR', 'POINT')
    attribute.data.foreach_set("color", np.tile([0.2140411, 0.0, 1.0, 1.0], len(grid.data.vertices)))
    settings = bpy.context.scene.segrefine
    settings.criterion, settings.colour_source, settings.colour_attribute = 'COLOUR', 'ATTRIBUTE', "paint"
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    call = fake.calls[-1]
    assert call["criterion"] == "colour" and np.allclose(call["vertex_colours"][0], [0.5, 0, 1], atol=1e-6)


def test_auto_segment_writes_initial_attribute(addon, fake, grid):
    with pytest.raises(RuntimeError, match="closed mesh"):
        bpy.ops.segrefine.auto_segment()
    sphere = sphere_object()
    assert bpy.ops.segrefine.auto_segment() == {'FINISHED'}
    assert "segrefine_initial" in sphere.data.attributes
    assert bpy.context.scene.segrefine.attribute_name == "segrefine_initial"
    assert bpy.ops.segrefine.refine() == {'FINISHED'}


@pytest.mark.parametrize("radius, subdivisions", [(1.0, 2), (50.0, 4)])
def test_curves_look_the_same_at_any_scale_and_resolution(addon, fake, scene, radius, subdivisions):
    sphere = sphere_object("Ball", subdivisions=subdivisions, radius=radius)
    set_face_int_attribute(sphere, "parts", (polygon_centres(sphere)[:, 2] > 0).astype(np.int32))
    scene.segrefine.segmentation_source, scene.segrefine.attribute_name = 'ATTRIBUTE', "parts"
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    curve = bpy.data.objects["Ball_segrefine"]
    diagonal = Vector(sphere.dimensions).length
    assert curve.data.bevel_depth == pytest.approx(0.004 * diagonal, rel=1e-3)  # 0.4 % of the diagonal
    material = curve.data.materials[0]
    colour = addon.outputs.CURVE_COLOUR
    assert tuple(material.diffuse_color)[:3] == pytest.approx(colour)
    inputs = material.node_tree.nodes["Principled BSDF"].inputs
    emission = inputs.get("Emission Color") or inputs.get("Emission")
    assert tuple(emission.default_value)[:3] == pytest.approx(colour) and inputs["Emission Strength"].default_value > 0


def test_the_preview_colour_stands_apart_from_the_selection_and_the_outputs(addon):
    theme = bpy.context.preferences.themes[0].view_3d
    preview = np.array(addon.outputs.PREVIEW_COLOUR)
    for other in (theme.object_active, theme.object_selected, theme.edge_select, addon.outputs.CURVE_COLOUR):
        assert np.abs(preview - np.array(other)[:3]).max() > 0.5, tuple(other)
