# SPDX-License-Identifier: GPL-3.0-or-later
"""Meshes as users make them, with the compiled core: Edit Mode (data not yet written back to the mesh), loose
vertices, n-gons left by Dissolve, zero-area and non-manifold faces (refused in Blender's terms, and selectable),
modifiers (the evaluated or the base mesh) and a non-uniform object scale (refined in world space)."""
import bmesh
import bpy
import numpy as np
import pytest
from helpers import grid_object, link, polygon_centres, set_face_int_attribute, snapshot, sphere_object
from mathutils import Matrix, Vector
from mathutils.bvhtree import BVHTree


def wavy_split(obj):
    centres = polygon_centres(obj)
    return (centres[:, 2] > 0.3 * np.sin(3 * np.arctan2(centres[:, 1], centres[:, 0]))).astype(np.int32)


def use_attribute(scene, name="parts", max_steps=200):
    scene.segrefine.segmentation_source = 'ATTRIBUTE'
    scene.segrefine.attribute_name = name
    scene.segrefine.max_steps = max_steps


def run(addon, obj):
    settings = addon.properties.settings_dict(bpy.context.scene.segrefine)
    return addon.jobs.run_synchronously(bpy.context, [obj], settings)[0]


def curve_world_points(addon, obj):
    curves, _, _ = addon.outputs.find_outputs(obj)
    assert len(curves) == 1
    return addon.outputs.world_points(curves[0])


def world_surface_distance(mesh_arrays, matrix_world, points):
    """Distance of world-space `points` to the triangles of `mesh_arrays` (object space) placed by `matrix_world`."""
    matrix = np.array(matrix_world)
    V = mesh_arrays.V @ matrix[:3, :3].T + matrix[:3, 3]
    tree = BVHTree.FromPolygons(V.tolist(), mesh_arrays.F.tolist(), all_triangles=True)
    return np.array([tree.find_nearest(Vector(point))[3] for point in points])


def written_labels(obj):
    values = np.empty(len(obj.data.polygons), np.int32)
    obj.data.attributes["segrefine_labels"].data.foreach_get("value", values)
    return values


def group_members(obj):
    members = {}
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            members.setdefault(obj.vertex_groups[element.group].name, []).append(vertex.index)
    return members


# Edit Mode ---------------------------------------------------------------------------------------------------------

def edit_mode_bmesh(obj):
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    bm = bmesh.from_edit_mesh(obj.data)
    bm.faces.ensure_lookup_table()
    return bm


def test_edit_mode_attribute_colours_and_materials_are_read_as_edited(addon, scene):
    grid = grid_object(segments=6)
    set_face_int_attribute(grid, "parts", np.zeros(36))
    grid.data.color_attributes.new("paint", 'FLOAT_COLOR', 'POINT')
    for name in ("a", "b", "c"):
        grid.data.materials.append(bpy.data.materials.new(name))
    labels = (np.arange(36) % 3).astype(np.int32)
    srgb = np.random.default_rng(2).uniform(0.05, 0.95, (49, 3))
    bm = edit_mode_bmesh(grid)
    parts = bm.faces.layers.int["parts"]
    paint = bm.verts.layers.float_color["paint"]
    for face in bm.faces:
        face[parts] = 10 + int(labels[face.index])
        face.material_index = int(labels[face.index])
    bm.verts.ensure_lookup_table()
    linear = addon.pipeline.linear_from_srgb(srgb)
    for vertex in bm.verts:
        vertex[paint] = (*linear[vertex.index], 1.0)
    bmesh.update_edit_mesh(grid.data)
    assert len(grid.data.attributes["parts"].data) == 0  # Edit Mode keeps the data where obj.data does not show it
    assert addon.label_input.read_face_labels(grid, 'ATTRIBUTE', "parts").tolist() == (labels + 10).tolist()
    assert addon.label_input.read_face_labels(grid, 'MATERIAL').tolist() == labels.tolist()
    colours = addon.colour_input.read_colours(grid, addon.mesh_input.read_mesh(grid), 'ATTRIBUTE', "paint")
    assert np.isfinite(colours["vertex_colours"]).all()
    assert np.abs(colours["vertex_colours"] - srgb).max() < 1e-5
    assert grid.mode == 'EDIT'
    bpy.ops.object.mode_set(mode='OBJECT')


@pytest.mark.parametrize("mesh_source", ['EVALUATED', 'BASE'])
def test_refine_in_edit_mode_writes_outputs_and_stays_in_edit_mode(addon, scene, mesh_source):
    """Labels assigned in Edit Mode only give the result of the same labels assigned in Object Mode."""
    use_attribute(scene)
    scene.segrefine.mesh_source = mesh_source
    reference = sphere_object("Reference", subdivisions=3)
    split = wavy_split(reference) * 4 + 3  # label values 3 and 7
    set_face_int_attribute(reference, "parts", split)
    run(addon, reference)
    sphere = sphere_object(subdivisions=3)
    set_face_int_attribute(sphere, "parts", np.zeros(len(sphere.data.polygons)))
    bm = edit_mode_bmesh(sphere)
    parts = bm.faces.layers.int["parts"]
    for face in bm.faces:
        face[parts] = int(split[face.index])
    bmesh.update_edit_mesh(sphere.data)
    bpy.ops.segrefine.refine()
    assert sphere.mode == 'EDIT' and bpy.context.mode == 'EDIT_MESH'
    bpy.ops.object.mode_set(mode='OBJECT')
    assert written_labels(sphere).tolist() == written_labels(reference).tolist()
    assert set(written_labels(sphere).tolist()) == {3, 7}
    assert group_members(sphere) == group_members(reference)
    assert np.abs(curve_world_points(addon, sphere) - curve_world_points(addon, reference)).max() < 1e-6
    parts_now = np.empty(len(sphere.data.polygons), np.int32)
    sphere.data.attributes["parts"].data.foreach_get("value", parts_now)
    assert parts_now.tolist() == split.tolist()  # the edits themselves survive the mode switches


# Loose vertices, dissolved n-gons, zero-area and non-manifold faces ------------------------------------------------

def test_loose_vertices_are_left_out_and_get_no_label(addon, scene):
    sphere = sphere_object(subdivisions=3)
    split = wavy_split(sphere) * 4 + 3
    set_face_int_attribute(sphere, "parts", split)
    sphere.data.vertices.add(3)  # loose vertices, as Dissolve with "Dissolve Vertices" off or a stray Add leaves
    loose = np.arange(len(sphere.data.vertices) - 3, len(sphere.data.vertices))
    for index, position in zip(loose, [(5, 0, 0), (0, 7, 0), (0, 0, -9)]):
        sphere.data.vertices[int(index)].co = position
    sphere.data.update()
    use_attribute(scene)
    job = run(addon, sphere)
    assert job.result.report["loose_vertices"] == 3
    assert (job.result.vertex_labels[loose] == -1).all()
    assert set(job.result.vertex_labels[:loose[0]].tolist()) == {3, 7}
    members = group_members(sphere)
    assert not any(int(i) in group for group in members.values() for i in loose)
    assert set(written_labels(sphere).tolist()) == {3, 7}
    assert world_surface_distance(job.mesh, sphere.matrix_world, curve_world_points(addon, sphere)).max() < 1e-5


def test_core_errors_name_blender_vertices_when_loose_ones_are_left_out(addon, scene):
    source = sphere_object("Source", subdivisions=2)
    co = [tuple(v.co) for v in source.data.vertices]
    faces = [tuple(i + 1 for i in polygon.vertices) for polygon in source.data.polygons]
    mesh = bpy.data.meshes.new("Shifted")
    mesh.from_pydata([(3.0, 3.0, 3.0)] + co, [], faces)  # vertex 0 is loose: the core numbers the others one less
    obj = link(bpy.data.objects.new("Shifted", mesh))
    set_face_int_attribute(obj, "parts", wavy_split(obj))
    mesh.vertices[10].co = (float("nan"), 0.0, 0.0)
    use_attribute(scene)
    with pytest.raises(RuntimeError, match=r"vertex 10 has a non-finite coordinate"):
        bpy.ops.segrefine.refine(objects="Shifted")


def dissolved_sphere():
    """A UV sphere whose polar caps and a band of quads were dissolved into n-gons."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
    obj = bpy.context.active_object
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    for select in (lambda c: c.z > 0.8, lambda c: c.z < -0.8, lambda c: 0.25 < c.z < 0.55 and c.x > 0.0):
        bmesh.ops.dissolve_faces(bm, faces=[f for f in bm.faces if select(f.calc_center_median())], use_verts=False)
    bm.to_mesh(obj.data)
    bm.free()
    return obj


def test_refine_dissolved_ngons_labels_back_on_their_polygons(addon, scene):
    obj = dissolved_sphere()
    sizes = [len(polygon.vertices) for polygon in obj.data.polygons]
    assert max(sizes) >= 24  # n-gons, as Dissolve leaves them
    centres = polygon_centres(obj)
    split = np.where(centres[:, 0] > 0.1 * np.sin(4 * centres[:, 2]), 5, 2).astype(np.int32)
    set_face_int_attribute(obj, "parts", split)
    before = snapshot()
    use_attribute(scene)
    job = run(addon, obj)
    values = written_labels(obj)
    assert len(values) == len(obj.data.polygons) and set(values.tolist()) == {2, 5}
    # Each polygon's label is the one covering most of its triangles' area.
    expected = addon.pipeline.polygon_labels_from_triangles(
        values[job.mesh.triangle_polygons], job.mesh.triangle_polygons,
        addon.pipeline.triangle_areas(job.mesh.V, job.mesh.F), job.mesh.polygon_count)
    assert values.tolist() == expected.tolist()
    assert world_surface_distance(job.mesh, obj.matrix_world, curve_world_points(addon, obj)).max() < 1e-5
    after = snapshot()
    assert after["mesh " + obj.data.name][1:] == before["mesh " + obj.data.name][1:]  # same vertices and polygons


def tetrahedron_with_quad():
    """A tetrahedron whose faces (a, b, d) and (b, c, d) were dissolved into the quad (a, b, c, d): Blender splits a
    quad along its first and third corners, a-c, which the two other faces already share."""
    a, b, c, d = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (2.0, 0.0, 0.0), (1.0, -1.0, 1.0)
    mesh = bpy.data.meshes.new("Tent")
    mesh.from_pydata([a, b, c, d], [], [(0, 1, 2, 3), (0, 2, 1), (0, 3, 2)])
    mesh.update()
    return link(bpy.data.objects.new("Tent", mesh))


def triangle_edge_uses(F):
    sides = np.sort(np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    return np.unique(sides, axis=0, return_counts=True)[1]


def test_quad_whose_triangulation_doubles_an_edge_is_split_the_other_way(addon, scene):
    obj = tetrahedron_with_quad()
    obj.data.calc_loop_triangles()
    blender_F = np.array([tuple(t.vertices) for t in obj.data.loop_triangles])
    assert triangle_edge_uses(blender_F).max() > 2  # the core would call edge a-c non-manifold
    arrays = addon.mesh_input.read_mesh(obj)
    assert triangle_edge_uses(arrays.F).tolist() == [2] * 6
    assert np.bincount(arrays.triangle_polygons).tolist() == [2, 1, 1]
    loop_vertices = np.array([loop.vertex_index for loop in obj.data.loops])
    assert (loop_vertices[arrays.triangle_loops] == arrays.F).all()
    quad = arrays.F[arrays.triangle_polygons == 0]
    assert {frozenset(t) for t in quad.tolist()} == {frozenset((0, 1, 3)), frozenset((1, 2, 3))}


def test_quad_with_a_zero_area_triangle_is_split_the_other_way(addon, scene):
    grid = grid_object(segments=8, wave=0.0)
    mesh = grid.data
    target = 27  # an inner quad
    corners = list(mesh.polygons[target].vertices)
    mesh.vertices[corners[1]].co = (mesh.vertices[corners[0]].co + mesh.vertices[corners[2]].co) / 2
    mesh.update()
    mesh.calc_loop_triangles()
    assert min(t.area for t in mesh.loop_triangles) < 1e-9  # Blender splits the quad along corners 0-2
    arrays = addon.mesh_input.read_mesh(grid)
    areas = addon.pipeline.triangle_areas(arrays.V, arrays.F)
    assert areas.min() > 1e-3
    assert {frozenset(t) for t in arrays.F[arrays.triangle_polygons == target].tolist()} == {
        frozenset((corners[0], corners[1], corners[3])), frozenset((corners[1], corners[2], corners[3]))}
    extent = arrays.V.max(axis=0) - arrays.V.min(axis=0)
    assert np.isclose(areas.sum(), extent[0] * extent[1])  # the same surface: the flat square
    set_face_int_attribute(grid, "parts", (polygon_centres(grid)[:, 0] > 0).astype(np.int32))
    use_attribute(scene)
    job = run(addon, grid)
    assert world_surface_distance(job.mesh, grid.matrix_world, curve_world_points(addon, grid)).max() < 1e-5


def collapsed_quad_grid():
    """A flat grid where one quad's corners were moved onto one line (a zero-area face)."""
    grid = grid_object(segments=6, wave=0.0)
    centres = polygon_centres(grid)
    target = int(np.argmin(np.linalg.norm(centres[:, :2] - [0.5, 0.5], axis=1)))
    corners = list(grid.data.polygons[target].vertices)
    co = np.array([grid.data.vertices[i].co[:] for i in corners])
    low = co[:, 1].min()
    left, right = co[:, 0].min(), co[:, 0].max()
    for index in corners:
        vertex = grid.data.vertices[index]
        if vertex.co.y > low:
            vertex.co.y = low
            vertex.co.x = left + (0.25 if vertex.co.x < 0.5 * (left + right) else 0.75) * (right - left)
    grid.data.update()
    return grid, target


def test_zero_area_face_refused_with_its_polygon_and_selectable(addon, scene):
    grid, target = collapsed_quad_grid()
    set_face_int_attribute(grid, "parts", (polygon_centres(grid)[:, 0] > 0).astype(np.int32))
    use_attribute(scene)
    before = snapshot()
    with pytest.raises(RuntimeError, match=r"1 polygon of zero area \(polygon %d\).*Degenerate Dissolve" % target):
        bpy.ops.segrefine.refine()
    assert snapshot() == before
    error, _ = addon.mesh_input.mesh_problem(grid)
    assert error.polygons == [target] and max(error.polygons) < len(grid.data.polygons)
    bpy.ops.segrefine.select_problems()
    assert grid.mode == 'EDIT'
    bpy.ops.object.mode_set(mode='OBJECT')
    selected = np.zeros(len(grid.data.polygons), bool)
    grid.data.polygons.foreach_get("select", selected)
    assert np.flatnonzero(selected).tolist() == [target]


def test_edge_of_three_faces_refused_with_blender_indices_and_selectable(addon, scene):
    grid = grid_object(segments=4)
    mesh = grid.data
    uses = np.bincount([loop.edge_index for loop in mesh.loops], minlength=len(mesh.edges))
    ends = tuple(mesh.edges[int(np.flatnonzero(uses == 2)[0])].vertices)  # an edge between two quads
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.verts.ensure_lookup_table()
    a, b = (bm.verts[i] for i in ends)
    tip = bm.verts.new((a.co + b.co) / 2 + Vector((0.0, 0.0, 0.7)))
    bm.faces.new((a, b, tip))  # a fin standing on the edge
    bm.to_mesh(mesh)
    bm.free()
    edge_index = next(e.index for e in mesh.edges if set(e.vertices) == set(ends))
    set_face_int_attribute(grid, "parts", (polygon_centres(grid)[:, 1] > 0.3).astype(np.int32))
    use_attribute(scene)
    with pytest.raises(RuntimeError, match=r"1 edge of more than two faces \(edge %d, between vertices" % edge_index):
        bpy.ops.segrefine.refine()
    error, _ = addon.mesh_input.mesh_problem(grid)
    assert error.edges == [edge_index] and len(error.polygons) == 3
    assert all(p < len(mesh.polygons) for p in error.polygons) and all(v < len(mesh.vertices) for v in error.vertices)
    bpy.ops.segrefine.select_problems()
    bpy.ops.object.mode_set(mode='OBJECT')
    selected = np.zeros(len(mesh.edges), bool)
    mesh.edges.foreach_get("select", selected)
    assert selected[edge_index]


def test_vertex_joining_two_fans_refused_with_its_index(addon, scene):
    mesh = bpy.data.meshes.new("Bowtie")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0), (-1, 0, 0), (-1, -1, 0)], [], [(0, 1, 2), (0, 3, 4)])
    obj = link(bpy.data.objects.new("Bowtie", mesh))
    error, _ = addon.mesh_input.mesh_problem(obj)
    assert error.vertices == [0] and "1 vertex where separate fans of faces meet (vertex 0)" in str(error)


# Modifiers and transforms ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("source", ['FACE_MAPS', 'ATTRIBUTE', 'MATERIAL', 'SELECTION', 'VERTEX_GROUP',
                                    'COLOUR_REGIONS'])
def test_every_source_reads_the_same_from_the_evaluated_mesh(addon, scene, source):
    """The default (evaluated) mesh of an object without modifiers carries every input the base mesh does."""
    grid = grid_object(segments=6)
    centres = polygon_centres(grid)
    labels = np.where(centres[:, 0] > 0.2, 1, np.where(centres[:, 1] > 0.0, 2, 0)).astype(np.int32)
    mesh = grid.data
    if bpy.app.version < (4, 0, 0):
        for label in range(3):
            grid.face_maps.new(name="map%d" % label).add([int(i) for i in np.flatnonzero(labels == label)])
    else:
        set_face_int_attribute(grid, "face_maps", labels)
    set_face_int_attribute(grid, "parts", labels)
    for name in ("a", "b", "c"):
        mesh.materials.append(bpy.data.materials.new(name))
    mesh.polygons.foreach_set("material_index", labels)
    mesh.polygons.foreach_set("select", labels == 1)
    group = grid.vertex_groups.new(name="region")
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    group.add([int(i) for i in np.flatnonzero(co.reshape(-1, 3)[:, 0] > 0.1)], 1.0, 'REPLACE')
    paint = mesh.color_attributes.new("paint", 'FLOAT_COLOR', 'CORNER')
    palette = np.array([[0.8, 0.1, 0.1, 1.0], [0.1, 0.8, 0.1, 1.0], [0.1, 0.1, 0.8, 1.0]], np.float32)
    paint.data.foreach_set("color", np.repeat(palette[labels], 4, axis=0).ravel())
    arguments = dict(attribute_name="parts", vertex_group="region", colour_source='ATTRIBUTE', colour_attribute="paint")
    base = addon.label_input.read_face_labels(grid, source, **arguments)
    with addon.mesh_input.readable_mesh(grid, 'EVALUATED') as evaluated:
        assert evaluated is not grid.data
        assert addon.label_input.read_face_labels(grid, source, mesh=evaluated, **arguments).tolist() == base.tolist()
    assert len(np.unique(base)) >= 2



def subdivided_sphere(scene):
    sphere = sphere_object(subdivisions=3)
    set_face_int_attribute(sphere, "parts", wavy_split(sphere) * 4 + 3)
    modifier = sphere.modifiers.new("Subdivision", 'SUBSURF')
    modifier.levels = 1
    use_attribute(scene)
    return sphere


def test_subdivision_surface_refines_what_the_viewport_shows(addon, scene):
    sphere = subdivided_sphere(scene)
    base_polygons = len(sphere.data.polygons)
    base = snapshot()["mesh " + sphere.data.name]
    job = run(addon, sphere)
    assert job.mesh.source == "evaluated" and not job.mesh.base_topology
    assert job.mesh.polygon_count == 3 * base_polygons  # a triangle becomes three quads
    evaluated = sphere.evaluated_get(bpy.context.evaluated_depsgraph_get())
    assert len(evaluated.data.polygons) == job.mesh.polygon_count
    points = curve_world_points(addon, sphere)
    assert world_surface_distance(job.mesh, sphere.matrix_world, points).max() < 1e-5
    base_arrays = addon.mesh_input.read_mesh(sphere)
    assert world_surface_distance(base_arrays, sphere.matrix_world, points).max() > 1e-3  # not on the cage
    assert snapshot()["mesh " + sphere.data.name][1:] == base[1:]
    values = written_labels(sphere)
    assert len(values) == base_polygons and set(values.tolist()) == {3, 7}
    assert "evaluated mesh (Subdivision; labels mapped to the base mesh)" in job.line()
    curves, _, _ = addon.outputs.find_outputs(sphere)
    assert addon.outputs.last_run_mesh(sphere) == curves[0]["segrefine_mesh"]
    assert "Subdivision" in addon.outputs.last_run_mesh(sphere)


def test_base_mesh_option_ignores_the_modifier(addon, scene):
    sphere = subdivided_sphere(scene)
    scene.segrefine.mesh_source = 'BASE'
    job = run(addon, sphere)
    assert job.mesh.source == "base" and job.mesh.polygon_count == len(sphere.data.polygons)
    points = curve_world_points(addon, sphere)
    assert world_surface_distance(job.mesh, sphere.matrix_world, points).max() < 1e-5
    assert job.line().endswith("base mesh")
    assert written_labels(sphere).tolist() == job.result.polygon_labels.tolist()


def test_deform_modifier_keeps_labels_one_to_one(addon, scene):
    sphere = sphere_object(subdivisions=3)
    set_face_int_attribute(sphere, "parts", wavy_split(sphere) * 4 + 3)
    sphere.modifiers.new("Displace", 'DISPLACE').strength = 0.3  # moves vertices, keeps the topology
    use_attribute(scene)
    job = run(addon, sphere)
    assert job.mesh.base_topology and "Displace" in job.mesh.modifiers
    assert written_labels(sphere).tolist() == job.result.polygon_labels.tolist()
    assert world_surface_distance(job.mesh, sphere.matrix_world, curve_world_points(addon, sphere)).max() < 1e-5


def test_non_uniform_scale_refines_in_world_space(addon, scene):
    """The object scaled (2, 1, 0.5) and rotated gives the result of the same shape with the transform applied:
    lengths are measured in world space, so the scale cannot bend the boundaries."""
    scaled = sphere_object("Scaled", subdivisions=3)
    split = wavy_split(scaled) * 4 + 3
    set_face_int_attribute(scaled, "parts", split)
    transform = Matrix.Translation((1.0, 2.0, 0.0)) @ Matrix.Rotation(0.6, 4, 'X') @ Matrix.Diagonal((2.0, 1.0, 0.5,
                                                                                                          1.0))
    scaled.matrix_world = transform
    applied = sphere_object("Applied", subdivisions=3)
    set_face_int_attribute(applied, "parts", split)
    applied.data.transform(transform)
    bpy.context.view_layer.update()
    use_attribute(scene)
    scaled_job, applied_job = run(addon, scaled), run(addon, applied)
    assert written_labels(scaled).tolist() == written_labels(applied).tolist()
    scaled_points, applied_points = curve_world_points(addon, scaled), curve_world_points(addon, applied)
    assert np.abs(scaled_points - applied_points).max() < 1e-4
    assert world_surface_distance(scaled_job.mesh, scaled.matrix_world, scaled_points).max() < 1e-5
    assert world_surface_distance(applied_job.mesh, applied.matrix_world, applied_points).max() < 1e-5


def test_mirrored_object_keeps_its_orientation(addon, scene):
    """A negative scale mirrors the surface; the core sees it turned by -1 instead, so outside stays outside and the
    concave creases stay concave: the result is the unmirrored one, mirrored."""
    mirrored = sphere_object("Mirrored", subdivisions=3)
    split = wavy_split(mirrored) * 4 + 3
    set_face_int_attribute(mirrored, "parts", split)
    mirrored.scale = (-1.0, 1.0, 1.0)
    plain = sphere_object("Plain", subdivisions=3)
    set_face_int_attribute(plain, "parts", split)
    bpy.context.view_layer.update()
    use_attribute(scene)
    run(addon, mirrored)
    run(addon, plain)
    assert written_labels(mirrored).tolist() == written_labels(plain).tolist()
    mirrored_points = curve_world_points(addon, mirrored)
    assert np.abs(mirrored_points * [-1.0, 1.0, 1.0] - curve_world_points(addon, plain)).max() < 1e-4


def test_zero_scale_refused(addon, scene):
    sphere = sphere_object(subdivisions=2)
    set_face_int_attribute(sphere, "parts", wavy_split(sphere))
    sphere.scale = (1.0, 0.0, 1.0)
    bpy.context.view_layer.update()
    use_attribute(scene)
    with pytest.raises(RuntimeError, match="scale is zero along some axis"):
        bpy.ops.segrefine.refine()
