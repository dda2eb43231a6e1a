# SPDX-License-Identifier: GPL-3.0-or-later
"""Which objects a run refines (the selected meshes, active first, as Blender's own operators) and how outputs stay
attached to their source: by reference, so a renamed object's next run replaces its outputs."""
import bpy
import numpy as np
import pytest
from helpers import grid_object, polygon_centres, set_face_int_attribute


def labelled_grid(name):
    obj = grid_object(name, segments=4)
    set_face_int_attribute(obj, "parts", (polygon_centres(obj)[:, 0] > 0).astype(np.int32))
    return obj


@pytest.fixture
def two_grids(addon, fake):
    bpy.context.scene.segrefine.segmentation_source = 'ATTRIBUTE'
    bpy.context.scene.segrefine.attribute_name = "parts"
    first, second = labelled_grid("First"), labelled_grid("Second")
    first.select_set(True)
    return first, second


def test_a_camera_active_with_two_meshes_selected_refines_both(addon, two_grids):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(camera)
    camera.select_set(True)
    bpy.context.view_layer.objects.active = camera
    assert [obj.name for obj in addon.jobs.target_objects(bpy.context)] == ["First", "Second"]
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    for obj in two_grids:
        assert [curve.name for curve in addon.outputs.find_outputs(obj)[0]] == [obj.name + "_segrefine"]
    assert "Camera_segrefine" not in bpy.data.objects


def test_the_active_mesh_comes_first_and_unselected_meshes_are_left_alone(addon, two_grids):
    first, second = two_grids
    third = labelled_grid("Third")
    third.select_set(False)
    first.select_set(True)
    second.select_set(True)
    bpy.context.view_layer.objects.active = second
    assert [obj.name for obj in addon.jobs.target_objects(bpy.context)] == ["Second", "First"]
    for obj in (first, second, third):
        obj.select_set(False)
    assert [obj.name for obj in addon.jobs.target_objects(bpy.context)] == ["Second"]  # the active mesh alone


def test_rename_then_rerun_leaves_one_output_curve(addon, two_grids):
    first, second = two_grids
    second.select_set(False)
    bpy.context.view_layer.objects.active = first
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    first.name = "Renamed"
    assert [curve.name for curve in addon.outputs.find_outputs(first)[0]] == ["First_segrefine"]
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    curves = [obj for obj in bpy.data.objects if obj.type == 'CURVE']
    assert [curve.name for curve in curves] == ["Renamed_segrefine"]
    assert curves[0].parent == first and curves[0][addon.outputs.OUTPUT_TAG] == first
    assert addon.outputs.last_results(first) is not None


def test_a_duplicate_gets_outputs_of_its_own(addon, two_grids):
    first, second = two_grids
    second.select_set(False)
    bpy.context.view_layer.objects.active = first
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    copy = first.copy()
    copy.data = first.data.copy()
    copy.name = "Copy"
    bpy.context.scene.collection.objects.link(copy)
    first.select_set(False)
    copy.select_set(True)
    bpy.context.view_layer.objects.active = copy
    assert addon.outputs.find_outputs(copy)[0] == []
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    assert [c.name for c in addon.outputs.find_outputs(first)[0]] == ["First_segrefine"]
    assert [c.name for c in addon.outputs.find_outputs(copy)[0]] == ["Copy_segrefine"]
