# SPDX-License-Identifier: GPL-3.0-or-later
"""The outputs of a run, written to the scene, and read back.

Outputs of a run on object OBJ (all new data; earlier outputs of OBJ are replaced):
- curve object and curve data "OBJ_segrefine" (one POLY spline per boundary curve, object-space points, parented to
  OBJ with an identity parent inverse so it follows OBJ's transform), with a bevel and the material "OBJ_segrefine";
  it refers to OBJ by reference (OUTPUT_TAG), so renaming OBJ keeps it OBJ's, and keeps the run's results;
- vertex groups "segrefine_<label>" on OBJ, one per refined segment (weight 1);
- the INT face attribute "segrefine_labels" on OBJ's mesh (refined label of each polygon).
The curves lie on the mesh that was refined. The face attribute and vertex groups belong to the base mesh: when
modifiers keep the topology (deform modifiers) they are copied one to one, when they change it (subdivision,
decimate, remesh) each base polygon takes the refined label of the evaluated surface nearest to its centre, each base
vertex that of the nearest evaluated vertex.
Nothing else of the scene changes: active object, selection, active vertex group and attribute are kept.
"""
import json

import bpy
import numpy as np

from .mesh_input import InputError, get_array, mesh_description

LABEL_ATTRIBUTE = "segrefine_labels"
GROUP_PREFIX = "segrefine_"
OUTPUT_TAG = "segrefine_source"  # on the curve object: its source object (a reference, not a name)
MESH_TAG = "segrefine_mesh"  # on the curve object: which mesh the run refined (mesh_description)
RESULTS_TAG = "segrefine_results"  # on the curve object: the run's results.summarise, as JSON
# Output curves in a light blue; the live preview in magenta, apart from the selection's orange and the outputs.
CURVE_COLOUR = (0.1, 0.5, 1.0)
PREVIEW_COLOUR = (1.0, 0.15, 0.85)


def output_name(obj):
    return "%s_segrefine" % obj.name


def find_outputs(obj):
    """Earlier outputs of `obj`: (curve objects, vertex groups, face attribute or None)."""
    curve_objects = [candidate for candidate in bpy.data.objects if candidate.get(OUTPUT_TAG) == obj]
    groups = [group for group in obj.vertex_groups if group.name.startswith(GROUP_PREFIX)]
    return curve_objects, groups, obj.data.attributes.get(LABEL_ATTRIBUTE)


def remove_outputs(obj):
    curve_objects, groups, attribute = find_outputs(obj)
    for curve_object in curve_objects:
        _remove_curve_object(curve_object)
    active_group = obj.vertex_groups.active_index
    active_name = obj.vertex_groups[active_group].name if 0 <= active_group < len(obj.vertex_groups) else None
    for group in groups:
        obj.vertex_groups.remove(group)
    if active_name is not None and active_name in obj.vertex_groups:
        obj.vertex_groups.active_index = obj.vertex_groups[active_name].index
    if attribute is not None:
        obj.data.attributes.remove(attribute)


def _remove_curve_object(curve_object):
    curve = curve_object.data
    materials = [material for material in curve.materials if material is not None]
    bpy.data.objects.remove(curve_object)
    if curve.users == 0:
        bpy.data.curves.remove(curve)
    for material in materials:
        if material.users == 0:
            bpy.data.materials.remove(material)


def curve_radius(mesh_arrays, thickness):
    """The output curves' bevel radius: `thickness` percent of the refined mesh's bounding-box diagonal (object
    space, as the curve points), so the curves look the same on any mesh's scale and resolution."""
    V = mesh_arrays.V
    return 0.01 * thickness * float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))


def build_curve_data(name, curves, bevel_depth):
    """A new 3D curve datablock with one POLY spline per curve (points in object space)."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth = bevel_depth
    curve.bevel_resolution = 2
    curve.use_fill_caps = True
    set_curve_splines(curve, curves)
    return curve


def set_curve_splines(curve, curves):
    curve.splines.clear()
    for item in curves:
        points = np.asarray(item["points"], dtype=np.float64)
        spline = curve.splines.new('POLY')
        spline.points.add(len(points) - 1)
        homogeneous = np.ones((len(points), 4))
        homogeneous[:, :3] = points
        spline.points.foreach_set("co", homogeneous.ravel())
        spline.use_cyclic_u = bool(item.get("closed", False))


def build_material(name, colour):
    """A material that shows `colour` brightly: as the Solid viewport's material colour, and in Material Preview
    and renders as the Principled BSDF's base colour plus the same emission (curves are thin: shading darkens
    them)."""
    material = bpy.data.materials.new(name)
    material.diffuse_color = (*colour, 1.0)
    material.roughness = 1.0
    material.use_nodes = True
    principled = material.node_tree.nodes.get("Principled BSDF")
    if principled is not None:
        inputs = principled.inputs
        inputs["Base Color"].default_value = (*colour, 1.0)
        emission = inputs.get("Emission Color") or inputs.get("Emission")  # renamed in Blender 4.0
        emission.default_value = (*colour, 1.0)
        inputs["Emission Strength"].default_value = 1.0
    return material


def check_writable(obj, mesh_arrays, result):
    """InputError unless `result` still fits obj's base mesh (it may have been edited while the core ran)."""
    mesh = obj.data
    if mesh_arrays.base_topology and (len(mesh.polygons), len(mesh.vertices)) != (
            len(result.polygon_labels), len(result.vertex_labels)):
        raise InputError("mesh %r changed while it was refined (%d polygons, %d vertices now, %d and %d before); run "
                         "again" % (mesh.name, len(mesh.polygons), len(mesh.vertices), len(result.polygon_labels),
                                    len(result.vertex_labels)))


def base_mesh_labels(obj, mesh_arrays, result):
    """(polygon labels, vertex labels) of obj's base mesh from a result on `mesh_arrays`: the same arrays when it has
    the base topology, else each base polygon takes the refined label of the evaluated triangle nearest to its centre
    and each base vertex that of the nearest evaluated vertex."""
    if mesh_arrays.base_topology:
        return result.polygon_labels, result.vertex_labels
    from mathutils.bvhtree import BVHTree
    from mathutils.kdtree import KDTree
    mesh = obj.data
    triangle_labels = np.asarray(result.polygon_labels)[mesh_arrays.triangle_polygons]
    tree = BVHTree.FromPolygons(mesh_arrays.V.tolist(), mesh_arrays.F.tolist(), all_triangles=True)
    centres = get_array(mesh.polygons, "center", np.float32, len(mesh.polygons), 3)
    polygon_labels = np.array([triangle_labels[tree.find_nearest(centre)[2]] for centre in centres.tolist()],
                              dtype=np.int32)
    kd = KDTree(len(mesh_arrays.V))
    for index, point in enumerate(mesh_arrays.V.tolist()):
        kd.insert(point, index)
    kd.balance()
    co = get_array(mesh.vertices, "co", np.float32, len(mesh.vertices), 3)
    vertex_labels = np.asarray(result.vertex_labels, dtype=np.int32)[[kd.find(point)[1] for point in co.tolist()]]
    return polygon_labels, vertex_labels


def write_outputs(obj, mesh_arrays, result, curve_thickness=0.4, summary=None, colour=CURVE_COLOUR):
    """Replace `obj`'s earlier outputs with the outputs of `result` (pipeline.RefineResult) on `mesh_arrays` (the
    mesh that was refined: base or evaluated), keeping `summary` (results.summarise) on the curve object. All or
    nothing: if building fails half-way, what was built is removed again and the old outputs stay."""
    created = []
    mesh = obj.data
    polygon_labels, vertex_labels = base_mesh_labels(obj, mesh_arrays, result)
    try:
        name = output_name(obj)
        curve = build_curve_data(name, result.curves, curve_radius(mesh_arrays, curve_thickness))
        created.append((bpy.data.curves, curve))
        material = build_material(name, colour)
        created.append((bpy.data.materials, material))
        curve.materials.append(material)
        curve_object = bpy.data.objects.new(name, curve)
        created.append((bpy.data.objects, curve_object))
    except Exception:
        for collection, datablock in reversed(created):
            collection.remove(datablock)
        raise
    # From here on only steps that cannot fail on valid data: the old outputs go, the new ones are attached.
    remove_outputs(obj)
    curve_object[OUTPUT_TAG] = obj
    curve_object[MESH_TAG] = mesh_description(mesh_arrays)
    if summary is not None:
        curve_object[RESULTS_TAG] = json.dumps(summary)
    curve_object.parent = obj
    curve_object.matrix_parent_inverse.identity()
    curve_object.name = name
    curve.name = name
    material.name = name
    for collection in (obj.users_collection or (bpy.context.scene.collection,)):
        collection.objects.link(curve_object)
    active_index = obj.vertex_groups.active_index
    labels = np.asarray(vertex_labels)
    for label in np.unique(labels[labels >= 0]):
        group = obj.vertex_groups.new(name="%s%d" % (GROUP_PREFIX, label))
        group.add(np.flatnonzero(labels == label).tolist(), 1.0, 'REPLACE')
    if active_index >= 0:
        obj.vertex_groups.active_index = active_index
    active_attribute = mesh.attributes.active_index if hasattr(mesh.attributes, "active_index") else None
    attribute = mesh.attributes.new(LABEL_ATTRIBUTE, 'INT', 'FACE')
    attribute.data.foreach_set("value", np.ascontiguousarray(polygon_labels, dtype=np.int32))
    if active_attribute is not None:
        mesh.attributes.active_index = active_attribute
    mesh.update()
    return curve_object


def world_points(curve_object):
    """World-space points of every spline of a curve object (tests and reports)."""
    matrix = np.array(curve_object.matrix_world)
    points = []
    for spline in curve_object.data.splines:
        co = get_array(spline.points, "co", np.float32, len(spline.points), 4).astype(np.float64)
        co[:, 3] = 1.0
        points.append((co @ matrix.T)[:, :3])
    return np.concatenate(points) if points else np.zeros((0, 3))


def last_run_mesh(obj):
    """mesh_description of obj's latest run (from its curve object), or None."""
    curve_objects = find_outputs(obj)[0] if obj is not None and obj.type == 'MESH' else []
    return curve_objects[0].get(MESH_TAG) if curve_objects else None


def last_results(obj):
    """The results.summarise of the latest run on `obj` (a mesh, or its output curve object), or None."""
    if obj is not None and obj.type == 'MESH':
        curve_objects = find_outputs(obj)[0]
        obj = curve_objects[0] if curve_objects else None
    text = obj.get(RESULTS_TAG) if obj is not None else None
    return json.loads(text) if isinstance(text, str) else None
