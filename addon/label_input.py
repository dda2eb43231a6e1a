# SPDX-License-Identifier: GPL-3.0-or-later
"""The initial segmentation of a Blender mesh object: per-polygon labels from face maps, attributes, materials, face
sets, the selection, a vertex group, colour regions or a curve drawn on the surface (SEGMENTATION_SOURCES), and the
user's names of those labels.
"""
import bpy
import numpy as np

from . import pipeline
from .colour_input import face_colours_from, read_colours
from .mesh_input import InputError, get_array, read_mesh, readable_mesh

# Segmentation sources: identifier, label, description (the panel's enum).
SEGMENTATION_SOURCES = (
    ("FACE_MAPS", "Face Maps", "Face maps (Blender < 4.0) or the INT attribute 'face_maps' they become in 4.0+"),
    ("ATTRIBUTE", "Attribute", "An INT face attribute (labels) or a BOOLEAN one (a region)"),
    ("MATERIAL", "Materials", "The material index of each face"),
    ("FACE_SETS", "Face Sets", "Sculpt face sets ('.sculpt_face_set', Blender 3.5+)"),
    ("SELECTION", "Selection", "The faces selected in edit mode, as a region"),
    ("VERTEX_GROUP", "Vertex Group", "A vertex group, as a region (faces whose vertices all weigh at least 0.5)"),
    ("COLOUR_REGIONS", "By Colour", "Regions of similar colour in the chosen colour source (Colours)"),
    ("CURVE", "Curve", "The region a closed curve object drawn on the surface encloses (the smaller side), "
     "the rest unlabelled"),
)


def _face_attribute(mesh, name, kinds=('INT', 'BOOLEAN')):
    attribute = mesh.attributes.get(name)
    if attribute is None:
        return None
    if attribute.domain != 'FACE' or attribute.data_type not in kinds:
        raise InputError("attribute %r is a %s %s attribute; segrefine reads INT or BOOLEAN face attributes"
                         % (name, attribute.domain, attribute.data_type))
    return attribute


def _attribute_values(attribute, count):
    if attribute.data_type == 'BOOLEAN':
        values = np.zeros(count, dtype=bool)
        attribute.data.foreach_get("value", values)
        return values.astype(np.int32)
    return get_array(attribute.data, "value", np.int32, count)


def read_face_labels(obj, source, attribute_name="", vertex_group="", colour_source="NONE", colour_attribute="",
                     image=None, region_curve=None, mesh=None, mesh_arrays=None):
    """Per-polygon int32 labels of `obj` from `source` (one of SEGMENTATION_SOURCES); -1 = unlabelled. Read from
    `mesh` (see readable_mesh; default: the base mesh, Edit Mode's state included) and `mesh_arrays` its read_mesh."""
    if mesh is None:
        with readable_mesh(obj) as mesh:
            return read_face_labels(obj, source, attribute_name, vertex_group, colour_source, colour_attribute,
                                    image, region_curve, mesh)
    count = len(mesh.polygons)
    if source == 'FACE_MAPS':
        layers = getattr(mesh, "face_maps", None)  # Blender < 4.0
        if layers is not None:
            if len(layers) == 0:
                raise InputError("object %r has no face maps assigned" % obj.name)
            return get_array(layers[0].data, "value", np.int32, count)
        attribute = _face_attribute(mesh, "face_maps", ('INT',))
        if attribute is None:
            raise InputError("mesh %r has no 'face_maps' attribute (Blender 4.0+ turns face maps into it)" % mesh.name)
        return _attribute_values(attribute, count)
    if source == 'ATTRIBUTE':
        if not attribute_name:
            raise InputError("choose a face attribute")
        attribute = _face_attribute(mesh, attribute_name)
        if attribute is None:
            raise InputError("mesh %r has no attribute %r" % (mesh.name, attribute_name))
        return _attribute_values(attribute, count)
    if source == 'MATERIAL':
        return get_array(mesh.polygons, "material_index", np.int32, count)
    if source == 'FACE_SETS':
        attribute = mesh.attributes.get(".sculpt_face_set")
        if attribute is None:
            if bpy.app.version < (3, 5, 0):
                raise InputError("Blender %s keeps sculpt face sets where Python cannot read them (3.5+ can); use "
                                 "face maps, materials or a face attribute instead" % bpy.app.version_string)
            raise InputError("mesh %r has no sculpt face sets" % mesh.name)
        return _attribute_values(attribute, count)
    if source == 'SELECTION':
        selected = np.zeros(count, dtype=bool)
        mesh.polygons.foreach_get("select", selected)
        if not selected.any():
            raise InputError("no face of %r is selected" % obj.name)
        return selected.astype(np.int32)
    if source == 'VERTEX_GROUP':
        group = obj.vertex_groups.get(vertex_group) if vertex_group else None
        if group is None:
            raise InputError("object %r has no vertex group %r" % (obj.name, vertex_group))
        weights = vertex_group_weights(obj, group.index, mesh)
        polygon_vertices = get_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        polygon_starts = get_array(mesh.polygons, "loop_start", np.int32, count)
        return pipeline.face_labels_from_vertex_weights(weights, polygon_vertices, polygon_starts)
    if source == 'COLOUR_REGIONS':
        colours = read_colours(obj, mesh_arrays or read_mesh(obj, mesh), colour_source, colour_attribute, image, mesh)
        if colours is None:
            raise InputError("colour regions need a colour source (a colour attribute or an image)")
        face_colours = face_colours_from(obj, colours, mesh)
        return pipeline.labels_from_colours(face_colours)
    if source == 'CURVE':
        return curve_region_labels(obj, region_curve, mesh_arrays or read_mesh(obj, mesh))
    raise InputError("unknown segmentation source %r" % source)


def segment_names(obj, source, vertex_group="", region_curve=None):
    """The user's name of each label that `source` gives (label: name), where the source names them: material slots,
    face maps (Blender < 4.0) and the regions; other labels go by their number."""
    if source == 'MATERIAL':
        return {index: slot.material.name if slot.material else "slot %d" % (index + 1)
                for index, slot in enumerate(obj.material_slots)}
    if source == 'FACE_MAPS' and hasattr(obj, "face_maps"):
        return {face_map.index: face_map.name for face_map in obj.face_maps}
    if source == 'SELECTION':
        return {1: "selected", 0: "unselected"}
    if source == 'VERTEX_GROUP':
        return {1: vertex_group, 0: "outside %s" % vertex_group}
    if source == 'CURVE' and region_curve is not None:
        return {0: region_curve.name}
    return {}


def curve_loops(curve_object, matrix):
    """Points (k, 3) of each spline of `curve_object`, mapped by `matrix` @ its world matrix: POLY and NURBS control
    points as they are, Bezier segments sampled at the curve's resolution."""
    from mathutils import Matrix, geometry
    transform = Matrix(matrix) @ curve_object.matrix_world
    loops = []
    for spline in curve_object.data.splines:
        if spline.type == 'BEZIER':
            knots = list(spline.bezier_points)
            segments = list(zip(knots, knots[1:] + knots[:1]))
            points = []
            for first, second in segments:
                samples = geometry.interpolate_bezier(first.co, first.handle_right, second.handle_left, second.co,
                                                      max(spline.resolution_u, 1) + 1)
                points.extend(samples[:-1])
            coordinates = [tuple(transform @ point) for point in points]
        else:
            coordinates = [tuple(transform @ point.co.xyz) for point in spline.points]
        loops.append(np.asarray(coordinates, dtype=np.float64).reshape(-1, 3))
    return loops


def curve_region_labels(obj, curve_object, arrays=None):
    """Per-polygon labels of the region(s) that the splines of `curve_object` enclose on `obj`: 0 inside, -1 outside.
    Each spline is a closed loop (cyclic or not), mapped into obj's local space; several splines give the union."""
    if curve_object is None:
        raise InputError("choose a curve object that draws the region on the surface")
    if curve_object.type != 'CURVE':
        raise InputError("%r is a %s, not a curve object" % (curve_object.name, curve_object.type.lower()))
    if len(curve_object.data.splines) == 0:
        raise InputError("curve %r has no splines" % curve_object.name)
    arrays = arrays or read_mesh(obj)
    inside = np.zeros(len(arrays.F), dtype=bool)
    for index, points in enumerate(curve_loops(curve_object, obj.matrix_world.inverted())):
        try:
            inside |= pipeline.region_from_polyline(arrays.V, arrays.F, points) == 0
        except ValueError as error:
            raise InputError("curve %r, spline %d: %s" % (curve_object.name, index, error)) from error
    return pipeline.polygon_labels_from_triangles(np.where(inside, 0, -1), arrays.triangle_polygons,
                                                  pipeline.triangle_areas(arrays.V, arrays.F), arrays.polygon_count)


def vertex_group_weights(obj, group_index, mesh=None):
    """Weights (n,) of vertex group `group_index` on `mesh` (default: obj.data), 0 where a vertex is not in it."""
    mesh = obj.data if mesh is None else mesh
    weights = np.zeros(len(mesh.vertices))
    for vertex in mesh.vertices:
        for element in vertex.groups:
            if element.group == group_index:
                weights[vertex.index] = element.weight
    return weights

