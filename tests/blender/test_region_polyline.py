# SPDX-License-Identifier: GPL-3.0-or-later
"""Interactive initial curves: the region a closed curve object drawn on the surface encloses
(pipeline.region_from_polyline, the segmentation source 'CURVE'), and refining from it through bpy.ops.segrefine."""
import math

import bpy
import numpy as np
import pytest
from helpers import snapshot, sphere_object
from mathutils import Matrix, Vector


def poly_curve(name, points, cyclic=True):
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    spline = curve.splines.new('POLY')
    spline.points.add(len(points) - 1)
    homogeneous = np.ones((len(points), 4))
    homogeneous[:, :3] = points
    spline.points.foreach_set("co", homogeneous.ravel())
    spline.use_cyclic_u = cyclic
    obj = bpy.data.objects.new(name, curve)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def circle(z, radius, count=40):
    angles = np.linspace(0, 2 * math.pi, count, endpoint=False)
    return np.stack([radius * np.cos(angles), radius * np.sin(angles), np.full(count, z)], axis=1)


def centres_and_areas(addon, obj):
    arrays = addon.mesh_input.read_mesh(obj)
    return arrays, arrays.V[arrays.F].mean(axis=1), addon.pipeline.triangle_areas(arrays.V, arrays.F)


def edge_length(arrays):
    V, F = arrays.V, arrays.F
    return float(np.mean(np.linalg.norm(V[F] - V[np.roll(F, 1, axis=1)], axis=2)))


def assert_cap(labels, centres, areas, height, edge):
    """labels (0 inside) form the cap z > height of the unit sphere, up to the edges next to the circle."""
    z = centres[:, 2] / np.linalg.norm(centres, axis=1)
    assert (labels[z > height + 1.5 * edge] == 0).all()
    assert (labels[z < height - 1.5 * edge] == -1).all()
    assert set(np.unique(labels).tolist()) == {-1, 0}
    cap_area = 2 * math.pi * (1 - height)
    assert abs(areas[labels == 0].sum() - cap_area) < 0.15 * cap_area


def test_region_from_polyline_cap_and_smaller_side(addon, scene):
    sphere = sphere_object(subdivisions=4)
    arrays, centres, areas = centres_and_areas(addon, sphere)
    edge = edge_length(arrays)
    height = 0.6
    ring = circle(height, math.sqrt(1 - height ** 2))
    labels = addon.pipeline.region_from_polyline(arrays.V, arrays.F, ring)
    assert labels.dtype == np.int32 and labels.shape == (len(arrays.F),)
    assert_cap(labels, centres, areas, height, edge)
    # The smaller side is inside whichever way the circle runs or where it starts; below the equator it is the south.
    assert (addon.pipeline.region_from_polyline(arrays.V, arrays.F, np.roll(ring[::-1], 7, axis=0)) == labels).all()
    south = addon.pipeline.region_from_polyline(arrays.V, arrays.F, ring * [1, 1, -1])
    assert_cap(south, centres * [1, 1, -1], areas, height, edge)


def test_region_from_polyline_errors(addon, scene):
    sphere = sphere_object(subdivisions=3)
    arrays = addon.mesh_input.read_mesh(sphere)
    with pytest.raises(ValueError, match="at least 3 points"):
        addon.pipeline.region_from_polyline(arrays.V, arrays.F, circle(0.5, 0.8, count=2))
    with pytest.raises(ValueError, match="fewer than 3 distinct"):
        addon.pipeline.region_from_polyline(arrays.V, arrays.F, circle(0.999, 0.01))
    bpy.ops.mesh.primitive_torus_add(major_radius=1.0, minor_radius=0.35, major_segments=24, minor_segments=12)
    torus = addon.mesh_input.read_mesh(bpy.context.active_object)
    angles = np.linspace(0, 2 * math.pi, 16, endpoint=False)
    around_tube = np.stack([1 + 0.35 * np.cos(angles), np.zeros(16), 0.35 * np.sin(angles)], axis=1)
    with pytest.raises(ValueError, match="does not separate"):
        addon.pipeline.region_from_polyline(torus.V, torus.F, around_tube)


def test_curve_source_bezier_in_world_space_and_inputs_unchanged(addon, scene):
    sphere = sphere_object(subdivisions=4)
    transform = Matrix.Translation(Vector((2.0, -1.0, 0.5))) @ Matrix.Rotation(0.7, 4, 'X') \
        @ Matrix.Diagonal((1.5, 1.5, 1.5, 1.0))
    sphere.matrix_world = transform
    height = 0.5
    bpy.ops.curve.primitive_bezier_circle_add(radius=math.sqrt(1 - height ** 2), location=(0, 0, height))
    ring = bpy.context.active_object
    ring.matrix_world = transform @ ring.matrix_world  # drawn on the moved sphere, in world space
    bpy.context.view_layer.objects.active = sphere
    bpy.context.view_layer.update()
    before = snapshot()
    labels = addon.label_input.read_face_labels(sphere, 'CURVE', region_curve=ring)
    assert snapshot() == before
    arrays, centres, areas = centres_and_areas(addon, sphere)
    polygon_labels = labels  # an icosphere's polygons are its triangles
    assert_cap(polygon_labels, centres, areas, height, edge_length(arrays))
    with pytest.raises(addon.mesh_input.InputError, match="choose a curve"):
        addon.label_input.read_face_labels(sphere, 'CURVE')
    with pytest.raises(addon.mesh_input.InputError, match="not a curve"):
        addon.label_input.read_face_labels(sphere, 'CURVE', region_curve=sphere)


def paint_two_colours(obj, height):
    """A POINT colour attribute: red above z = height + 0.1 sin(3 phi), grey-green below (scene-linear)."""
    mesh = obj.data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    above = co[:, 2] > height + 0.1 * np.sin(3 * np.arctan2(co[:, 1], co[:, 0]))
    colours = np.where(above[:, None], [0.6, 0.02, 0.02, 1.0], [0.05, 0.3, 0.08, 1.0]).astype(np.float32)
    attribute = mesh.color_attributes.new("paint", 'FLOAT_COLOR', 'POINT')
    attribute.data.foreach_set("color", colours.ravel())
    return above


def test_refine_colour_from_curve_region_through_operator(addon, scene):
    sphere = sphere_object(subdivisions=4)
    above = paint_two_colours(sphere, 0.1)
    poly_curve("Ring", circle(0.8, 0.6))
    settings = scene.segrefine
    settings.segmentation_source = 'CURVE'
    settings.region_curve = bpy.data.objects["Ring"]
    settings.criterion = 'COLOUR'
    settings.colour_source = 'ATTRIBUTE'
    settings.colour_attribute = "paint"
    settings.balloon = 5.0
    settings.max_steps = 3000
    bpy.context.view_layer.objects.active = sphere
    ring_points = np.array([tuple(p.co) for p in bpy.data.objects["Ring"].data.splines[0].points])
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    assert np.array([tuple(p.co) for p in bpy.data.objects["Ring"].data.splines[0].points]).tolist() \
        == ring_points.tolist()  # the input curve is untouched
    curves, groups, attribute = addon.outputs.find_outputs(sphere)
    assert len(curves) == 1 and len(curves[0].data.splines) >= 1
    labels = np.empty(len(sphere.data.polygons), np.int32)
    attribute.data.foreach_get("value", labels)
    # The cap grew to the colour edge: faces all of whose vertices are red are in it, all-green ones are not.
    polygon_vertices = np.array([tuple(p.vertices) for p in sphere.data.polygons])
    all_red, all_green = above[polygon_vertices].all(axis=1), (~above[polygon_vertices]).all(axis=1)
    assert (labels[all_red] == 0).mean() > 0.97
    assert (labels[all_green] != 0).mean() > 0.97


def necked_capsule(name="Capsule"):
    """An icosphere stretched to z in [-2, 2] with a neck of radius 0.5 at z = 0: r(z) = s(z) * sqrt(1 - (z/2)^2)."""
    obj = sphere_object(name, subdivisions=4)
    mesh = obj.data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3).astype(np.float64)
    co[:, 2] *= 2.0
    co[:, :2] *= neck_scale(co[:, 2])[:, None]
    mesh.vertices.foreach_set("co", co.astype(np.float32).ravel())
    mesh.update()
    return obj


def neck_scale(z):
    return 1.0 - 0.5 * np.exp(-(np.asarray(z) / 0.6) ** 2)


def test_refine_constriction_from_curve_region_through_operator(addon, scene):
    capsule = necked_capsule()
    z0 = 0.5
    poly_curve("Ring", circle(z0, float(neck_scale(z0)) * math.sqrt(1 - (z0 / 2) ** 2)))
    settings = scene.segrefine
    settings.segmentation_source = 'CURVE'
    settings.region_curve = bpy.data.objects["Ring"]
    settings.criterion = 'CONSTRICTION'
    settings.scheme = 'SEMI_IMPLICIT'
    settings.max_steps = 1500
    bpy.context.view_layer.objects.active = capsule
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    curves, _, _ = addon.outputs.find_outputs(capsule)
    points = addon.outputs.world_points(curves[0])
    assert len(curves[0].data.splines) == 1
    # It settled at the neck (z = 0, radius 0.5): within a few edges of it.
    assert abs(points[:, 2].mean()) < 0.15, points[:, 2].mean()
    assert np.abs(np.linalg.norm(points[:, :2], axis=1) - 0.5).mean() < 0.05
    length = np.linalg.norm(points - np.roll(points, 1, axis=0), axis=1).sum()  # one closed spline
    assert abs(length - math.pi) < 0.03 * math.pi, length  # the neck's perimeter 2 pi 0.5 (measured 3.139)
