# SPDX-License-Identifier: GPL-3.0-or-later
"""segrefine.cut in Blender: OBJECTS gives one object per segment on the original surface (moved, rotated,
non-uniformly scaled object) with UVs, colours, vertex weights and materials; MESH marks the seams exactly on the new edges; the
input is never modified. (Undo needs a window: ui_cut.py checks it under Xvfb.)"""
import bpy
import numpy as np
import pytest
from mathutils import Matrix, Vector
from mathutils.bvhtree import BVHTree

import helpers


def get(collection, attribute, dtype, count, width=1):
    values = np.empty(count * width, dtype=dtype)
    collection.foreach_get(attribute, values)
    return values.reshape(count, width) if width > 1 else values


def world_vertices(obj):
    co = get(obj.data.vertices, "co", np.float32, len(obj.data.vertices), 3).astype(np.float64)
    matrix = np.array(obj.matrix_world)
    return co @ matrix[:3, :3].T + matrix[:3, 3]


def world_area(obj):
    V = world_vertices(obj)
    obj.data.calc_loop_triangles()
    F = get(obj.data.loop_triangles, "vertices", np.int32, len(obj.data.loop_triangles), 3)
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()


def loop_positions(obj):
    mesh = obj.data
    co = get(mesh.vertices, "co", np.float32, len(mesh.vertices), 3).astype(np.float64)
    return co[get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))]


def loop_polygons(mesh):
    starts = get(mesh.polygons, "loop_start", np.int32, len(mesh.polygons))
    return np.repeat(np.arange(len(starts)), np.diff(np.append(starts, len(mesh.loops))))


@pytest.fixture
def sphere(scene):
    """A UV sphere (quads and triangles) in two segments by z, moved, rotated and non-uniformly scaled, with a UV map
    that has a seam (u jumps by 10 across x = 0), a point colour and a corner colour linear in position, and a
    material."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
    obj = bpy.context.active_object
    obj.name = "Ball"
    mesh = obj.data
    centres = helpers.polygon_centres(obj)
    helpers.set_face_int_attribute(obj, "parts", (centres[:, 2] > 0.23).astype(np.int32) * 5 + 2)
    positions = loop_positions(obj)
    shift = np.where(centres[loop_polygons(mesh), 0] > 0, 10.0, 0.0)
    uv = mesh.uv_layers[0] if len(mesh.uv_layers) else mesh.uv_layers.new(name="UVMap")
    uv.data.foreach_set("uv", np.column_stack([positions[:, 0] + shift, positions[:, 1]]).astype(np.float32).ravel())
    point = mesh.color_attributes.new("tint", 'FLOAT_COLOR', 'POINT')
    co = get(mesh.vertices, "co", np.float32, len(mesh.vertices), 3).astype(np.float64)
    point.data.foreach_set("color", np.column_stack([0.5 + 0.2 * co, np.ones(len(co))]).astype(np.float32).ravel())
    corner = mesh.color_attributes.new("paint", 'FLOAT_COLOR', 'CORNER')
    corner.data.foreach_set("color", np.column_stack([0.5 + 0.1 * positions, np.ones(len(positions))])
                            .astype(np.float32).ravel())
    mesh.materials.append(bpy.data.materials.new("Skin"))
    group = obj.vertex_groups.new(name="weight")
    for vertex, (x, y, z) in enumerate(co):
        group.add([vertex], 0.5 + 0.3 * x, 'REPLACE')
    obj.matrix_world = (Matrix.Translation((1.0, -2.0, 0.5)) @ Matrix.Rotation(0.7, 4, Vector((1, 2, 3)).normalized())
                        @ Matrix.Diagonal((1.5, 0.8, 1.2, 1.0)))
    settings = scene.segrefine
    settings.segmentation_source = 'ATTRIBUTE'
    settings.attribute_name = "parts"
    settings.criterion = 'CONSTRICTION'
    settings.max_steps = 100
    bpy.context.view_layer.update()
    return obj


def fingerprint(obj):
    """The input's data: positions, polygons, every attribute's values, materials, vertex groups."""
    mesh = obj.data
    values = {"co": world_vertices(obj).tobytes(), "polygons": len(mesh.polygons),
              "materials": [m.name for m in mesh.materials], "groups": [g.name for g in obj.vertex_groups]}
    for attribute in mesh.attributes:
        if attribute.data_type == 'STRING':
            continue
        field = "color" if attribute.data_type in ('FLOAT_COLOR', 'BYTE_COLOR') else \
            "vector" if attribute.data_type in ('FLOAT_VECTOR', 'FLOAT2') else "value"
        width = {'INT32_2D': 2, 'FLOAT2': 2, 'FLOAT_VECTOR': 3, 'FLOAT_COLOR': 4, 'BYTE_COLOR': 4,
                 'QUATERNION': 4}.get(attribute.data_type, 1)  # values per element (4.x has INT32_2D edges)
        data = np.empty(len(attribute.data) * width, dtype=bool if attribute.data_type == 'BOOLEAN' else np.float64)
        attribute.data.foreach_get(field, data)
        values["attribute " + attribute.name] = data.tobytes()
    return values


def test_objects_mode_gives_one_object_per_segment_on_the_surface(sphere):
    before = fingerprint(sphere)
    names_before = {obj.name for obj in bpy.data.objects}
    assert bpy.ops.segrefine.cut(mode='OBJECTS') == {'FINISHED'}
    assert fingerprint(sphere) == before, "the input mesh and its attributes are unchanged"
    parts = [obj for obj in bpy.data.objects if obj.name not in names_before]
    assert sorted(obj.name for obj in parts) == ["Ball_2", "Ball_7"]
    # Every vertex of every part lies on the original surface in world space.
    V = world_vertices(sphere)
    sphere.data.calc_loop_triangles()
    F = get(sphere.data.loop_triangles, "vertices", np.int32, len(sphere.data.loop_triangles), 3)
    tree = BVHTree.FromPolygons(V.tolist(), F.tolist())
    for part in parts:
        assert np.allclose(np.array(part.matrix_world), np.array(sphere.matrix_world), atol=1e-6)
        for point in world_vertices(part):
            assert tree.find_nearest(Vector(point))[3] < 1e-6
        assert [m.name for m in part.data.materials] == ["Skin"]
        assert any(len(polygon.vertices) == 4 for polygon in part.data.polygons), "quads away from the cut stay"
        assert "UVMap" in part.data.uv_layers and {"tint", "paint"} <= set(part.data.color_attributes.keys())
        values = set(get(part.data.attributes["segrefine_segment"].data, "value", np.int32, len(part.data.polygons)))
        assert values == {int(part.name.split("_")[1])}
    assert np.isclose(sum(world_area(part) for part in parts), world_area(sphere), rtol=1e-5)


def test_objects_mode_interpolates_uvs_and_colours(sphere):
    bpy.ops.segrefine.cut(mode='OBJECTS')
    for name in ("Ball_2", "Ball_7"):
        mesh = bpy.data.objects[name].data
        positions = loop_positions(bpy.data.objects[name])
        uv = get(mesh.uv_layers["UVMap"].data, "uv", np.float32, len(mesh.loops), 2)
        offset = uv[:, 0] - positions[:, 0]
        assert np.all(np.isclose(offset, 0, atol=1e-5) | np.isclose(offset, 10, atol=1e-5))
        assert np.allclose(uv[:, 1], positions[:, 1], atol=1e-5)
        # The seam stays split: within a polygon every corner has the same offset.
        polygon = loop_polygons(mesh)
        rounded = np.round(offset / 10)
        assert np.all(rounded == rounded[np.searchsorted(polygon, polygon)])
        co = get(mesh.vertices, "co", np.float32, len(mesh.vertices), 3)
        tint = get(mesh.color_attributes["tint"].data, "color", np.float32, len(mesh.vertices), 4)
        assert np.allclose(tint[:, :3], 0.5 + 0.2 * co, atol=1e-5)
        paint = get(mesh.color_attributes["paint"].data, "color", np.float32, len(mesh.loops), 4)
        assert np.allclose(paint[:, :3], 0.5 + 0.1 * positions, atol=1e-5)
        group = bpy.data.objects[name].vertex_groups["weight"].index
        weights = np.array([next(g.weight for g in v.groups if g.group == group) for v in mesh.vertices])
        assert np.allclose(weights, 0.5 + 0.3 * co[:, 0], atol=1e-5)


def test_mesh_mode_marks_seams_exactly_on_the_new_edges(sphere):
    before = fingerprint(sphere)
    assert bpy.ops.segrefine.cut(mode='MESH', mark_sharp=True) == {'FINISHED'}
    assert fingerprint(sphere) == before
    mesh = bpy.data.objects["Ball_cut"].data
    labels = get(mesh.attributes["segrefine_segment"].data, "value", np.int32, len(mesh.polygons))
    assert set(labels) == {2, 7}
    # An edge is a seam exactly when its two polygons are in different segments (a sphere: no boundary).
    edge_polygons = {}
    for polygon in mesh.polygons:
        for key in polygon.edge_keys:
            edge_polygons.setdefault(key, []).append(polygon.index)
    seam = get(mesh.edges, "use_seam", bool, len(mesh.edges))
    sharp = get(mesh.edges, "use_edge_sharp", bool, len(mesh.edges))
    assert seam.any()
    for edge in mesh.edges:
        a, b = edge_polygons[edge.key]
        assert seam[edge.index] == (labels[a] != labels[b])
    assert np.array_equal(seam, sharp)
    if bpy.app.version >= (3, 5, 0):
        face_sets = get(mesh.attributes[".sculpt_face_set"].data, "value", np.int32, len(mesh.polygons))
        assert np.array_equal(face_sets, np.where(labels == 2, 1, 2))
    assert np.isclose(world_area(bpy.data.objects["Ball_cut"]), world_area(sphere), rtol=1e-5)


def test_bad_input_reports_and_creates_nothing(sphere):
    bpy.context.scene.segrefine.attribute_name = "missing"
    names = {obj.name for obj in bpy.data.objects}
    with pytest.raises(RuntimeError, match="no attribute 'missing'"):
        bpy.ops.segrefine.cut(mode='OBJECTS')
    assert {obj.name for obj in bpy.data.objects} == names


def test_a_part_pinched_at_a_vertex_gets_one_vertex_per_fan(addon):
    from segrefine import cut
    # Two triangles touching only at vertex 0, and a quad sharing an edge with the first: vertex 0 splits in two.
    loops = np.array([0, 1, 2, 0, 3, 4, 1, 5, 6, 2])
    used, local = cut.fan_vertices(loops, np.array([3, 3, 4]))
    assert sorted(used.tolist()) == [0, 0, 1, 2, 3, 4, 5, 6]
    assert np.array_equal(used[local], loops)
    assert local[0] != local[3] and local[1] == local[6] and local[2] == local[9]


def test_a_cubes_sides_refine_and_cut_into_six_parts(scene):
    # Six polygons, one side each: too coarse for their level sets, so the core refines them on its working mesh
    # (long edges split) and answers in the cube's polygons.
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = bpy.context.active_object
    helpers.set_face_int_attribute(cube, "sides", np.arange(6, dtype=np.int32))
    settings = scene.segrefine
    settings.segmentation_source, settings.attribute_name = 'ATTRIBUTE', "sides"
    names_before = {obj.name for obj in bpy.data.objects}
    assert bpy.ops.segrefine.cut(mode='OBJECTS') == {'FINISHED'}
    parts = [obj for obj in bpy.data.objects if obj.name not in names_before]
    assert len(parts) == 6
    assert np.isclose(sum(world_area(part) for part in parts), 24.0, rtol=1e-5)
    assert all(3.0 < world_area(part) < 5.0 for part in parts), "each side's part near its side's area, 4"


def test_refining_a_cube_says_it_was_too_coarse(addon, scene):
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = bpy.context.active_object
    helpers.set_face_int_attribute(cube, "sides", np.arange(6, dtype=np.int32))
    settings = scene.segrefine
    settings.segmentation_source, settings.attribute_name = 'ATTRIBUTE', "sides"
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    summary = addon.outputs.last_results(cube)
    assert summary["segments_after"] == 6 and summary["vanished"] == [] and summary["working_faces"] > 1000
    rows = [text for text, _ in addon.results.rows(summary)]
    assert "Too coarse for its segments: refined on %d faces" % summary["working_faces"] in rows
