# SPDX-License-Identifier: GPL-3.0-or-later
"""Every input source read correctly on generated objects (mesh_input.read_mesh, label_input.read_face_labels,
colour_input.read_colours)."""
import bpy
import numpy as np
import pytest
from helpers import grid_object, polygon_centres, set_face_int_attribute


@pytest.fixture
def grid(scene):
    return grid_object(segments=6)


def halves(obj):
    return (polygon_centres(obj)[:, 0] > 0).astype(np.int32)


def test_mesh_triangulated_through_loop_triangles(addon, grid):
    arrays = addon.mesh_input.read_mesh(grid)
    assert arrays.V.shape == (49, 3) and arrays.V.dtype == np.float64
    assert arrays.F.shape == (72, 3) and arrays.F.dtype == np.int32
    assert arrays.polygon_count == 36
    assert np.bincount(arrays.triangle_polygons).tolist() == [2] * 36
    loop_vertices = np.empty(len(grid.data.loops), np.int32)
    grid.data.loops.foreach_get("vertex_index", loop_vertices)
    assert (loop_vertices[arrays.triangle_loops] == arrays.F).all()


def test_face_maps(addon, grid):
    expected = halves(grid)
    if bpy.app.version < (4, 0, 0):
        left, right = grid.face_maps.new(name="left"), grid.face_maps.new(name="right")
        left.add([int(i) for i in np.flatnonzero(expected == 0)])
        right.add([int(i) for i in np.flatnonzero(expected == 1)[1:]])
        expected[np.flatnonzero(expected == 1)[0]] = -1  # one face left unassigned
    else:  # 4.0+ files carry face maps as an INT attribute
        expected[np.flatnonzero(expected == 1)[0]] = -1
        set_face_int_attribute(grid, "face_maps", expected)
    assert addon.label_input.read_face_labels(grid, 'FACE_MAPS').tolist() == expected.tolist()


def test_int_and_boolean_attributes(addon, grid):
    labels = (np.arange(36) % 3).astype(np.int32)
    set_face_int_attribute(grid, "parts", labels)
    set_face_int_attribute(grid, "map_left", halves(grid) == 0, 'BOOLEAN')
    assert addon.label_input.read_face_labels(grid, 'ATTRIBUTE', "parts").tolist() == labels.tolist()
    assert addon.label_input.read_face_labels(grid, 'ATTRIBUTE', "map_left").tolist() == (1 - halves(grid)).tolist()
    with pytest.raises(addon.mesh_input.InputError, match="no attribute 'nope'"):
        addon.label_input.read_face_labels(grid, 'ATTRIBUTE', "nope")
    grid.data.attributes.new("weights", 'FLOAT', 'FACE')
    with pytest.raises(addon.mesh_input.InputError, match="INT or BOOLEAN"):
        addon.label_input.read_face_labels(grid, 'ATTRIBUTE', "weights")


def test_material_indices(addon, grid):
    for name in ("a", "b", "c"):
        grid.data.materials.append(bpy.data.materials.new(name))
    labels = (np.arange(36) % 3).astype(np.int32)
    grid.data.polygons.foreach_set("material_index", labels)
    assert addon.label_input.read_face_labels(grid, 'MATERIAL').tolist() == labels.tolist()


def test_sculpt_face_sets(addon, grid):
    if bpy.app.version < (3, 5, 0):
        with pytest.raises(addon.mesh_input.InputError, match="3.5"):
            addon.label_input.read_face_labels(grid, 'FACE_SETS')
    else:
        labels = (halves(grid) + 1).astype(np.int32)
        set_face_int_attribute(grid, ".sculpt_face_set", labels)
        assert addon.label_input.read_face_labels(grid, 'FACE_SETS').tolist() == labels.tolist()


def test_selected_faces_object_and_edit_mode(addon, grid):
    grid.data.polygons.foreach_set("select", halves(grid).astype(bool))
    assert addon.label_input.read_face_labels(grid, 'SELECTION').tolist() == halves(grid).tolist()
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    assert addon.label_input.read_face_labels(grid, 'SELECTION').tolist() == [1] * 36
    bpy.ops.mesh.select_all(action='DESELECT')
    with pytest.raises(addon.mesh_input.InputError, match="no face"):
        addon.label_input.read_face_labels(grid, 'SELECTION')
    bpy.ops.object.mode_set(mode='OBJECT')


def test_vertex_group_region(addon, grid):
    group = grid.vertex_groups.new(name="region")
    co = np.empty(len(grid.data.vertices) * 3, np.float32)
    grid.data.vertices.foreach_get("co", co)
    group.add([int(i) for i in np.flatnonzero(co.reshape(-1, 3)[:, 0] > -1e-6)], 1.0, 'REPLACE')
    labels = addon.label_input.read_face_labels(grid, 'VERTEX_GROUP', vertex_group="region")
    assert labels.tolist() == halves(grid).tolist()
    with pytest.raises(addon.mesh_input.InputError, match="no vertex group"):
        addon.label_input.read_face_labels(grid, 'VERTEX_GROUP', vertex_group="other")


@pytest.mark.parametrize("domain", ['POINT', 'CORNER'])
@pytest.mark.parametrize("data_type", ['FLOAT_COLOR', 'BYTE_COLOR'])
def test_colour_attributes_scene_linear_to_srgb(addon, grid, domain, data_type):
    mesh = grid.data
    count = len(mesh.vertices) if domain == 'POINT' else len(mesh.loops)
    srgb = np.random.default_rng(1).uniform(0, 1, (count, 3))
    linear = np.concatenate([addon.pipeline.linear_from_srgb(srgb), np.ones((count, 1))], axis=1)
    attribute = mesh.color_attributes.new("paint", data_type, domain)
    attribute.data.foreach_set("color", linear.astype(np.float32).ravel())
    arrays = addon.mesh_input.read_mesh(grid)
    colours = addon.colour_input.read_colours(grid, arrays, 'ATTRIBUTE', "paint")
    tolerance = 1e-5 if data_type == 'FLOAT_COLOR' else 0.6 / 255  # bytes store sRGB
    if domain == 'POINT':
        assert np.abs(colours["vertex_colours"] - srgb).max() < tolerance
    else:
        assert colours["corner_colours"].shape == (len(arrays.F), 3, 3)
        assert np.abs(colours["corner_colours"] - srgb[arrays.triangle_loops]).max() < tolerance


def test_image_texture_through_active_uv_map(addon, grid):
    image = bpy.data.images.new("paint", 16, 8)
    pixels = np.zeros((8, 16, 4), np.float32)
    pixels[..., 3] = 1.0
    pixels[:, 8:, 1] = 1.0  # right half green (sRGB byte image: values stored as sRGB)
    pixels[:, :8, 0] = 0.5
    image.pixels.foreach_set(pixels.ravel())
    arrays = addon.mesh_input.read_mesh(grid)
    corner = addon.colour_input.read_colours(grid, arrays, 'IMAGE', image=image)["corner_colours"]
    uv = np.empty(len(grid.data.loops) * 2, np.float32)
    grid.data.uv_layers.active.data.foreach_get("uv", uv)
    u = uv.reshape(-1, 2)[arrays.triangle_loops][..., 0]
    far_left, far_right = (u > 0.05) & (u < 0.45), (u > 0.55) & (u < 0.95)  # repeat blends at 0 and 1
    assert np.allclose(corner[far_left], [0.5, 0, 0], atol=1 / 255)
    assert np.allclose(corner[far_right], [0, 1, 0], atol=1 / 255)
    grid.data.uv_layers.remove(grid.data.uv_layers.active)
    with pytest.raises(addon.mesh_input.InputError, match="no UV map"):
        addon.colour_input.read_colours(grid, arrays, 'IMAGE', image=image)


def test_colour_regions_as_segmentation(addon, grid):
    mesh = grid.data
    left = halves(grid) == 0
    colours = np.tile([0.1, 0.6, 0.1, 1.0], (len(mesh.loops), 1)).astype(np.float32)
    starts = np.empty(len(mesh.polygons), np.int32)
    mesh.polygons.foreach_get("loop_start", starts)
    for polygon in np.flatnonzero(left):
        colours[starts[polygon]:starts[polygon] + 4] = [0.8, 0.05, 0.05, 1.0]
    attribute = mesh.color_attributes.new("paint", 'FLOAT_COLOR', 'CORNER')
    attribute.data.foreach_set("color", colours.ravel())
    labels = addon.label_input.read_face_labels(grid, 'COLOUR_REGIONS', colour_source='ATTRIBUTE',
                                                colour_attribute="paint")
    assert len(set(labels[left])) == 1 and len(set(labels[~left])) == 1 and labels[left][0] != labels[~left][0]
