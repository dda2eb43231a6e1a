# SPDX-License-Identifier: GPL-3.0-or-later
"""bpy <-> numpy: read meshes, segmentations and colours from Blender objects, write the refined outputs.

Which mesh: the base mesh (`obj.data`), never the modifier-evaluated one. The outputs (vertex groups, the face
attribute) are indexed by the base mesh's vertices and polygons, and modifiers that change topology (subdivision,
decimate, remesh) would leave no way to map them back. Curves are computed on the base mesh and lie on it; apply the
modifiers first to refine the shape you see.

Outputs of a run on object OBJ (all new data; earlier outputs of OBJ are replaced):
- curve object and curve data "OBJ_segrefine" (one POLY spline per boundary curve, object-space points, parented to
  OBJ with an identity parent inverse so it follows OBJ's transform), with a bevel and the material "OBJ_segrefine";
- vertex groups "segrefine_<label>" on OBJ, one per refined segment (weight 1);
- the INT face attribute "segrefine_labels" on OBJ's mesh (refined label of each polygon).
Nothing else of the scene changes: active object, selection, active vertex group and attribute are kept.
"""
import bpy
import numpy as np

from . import pipeline

LABEL_ATTRIBUTE = "segrefine_labels"
GROUP_PREFIX = "segrefine_"
OUTPUT_TAG = "segrefine_source"

# Segmentation sources: identifier, label, description (the panel's enum).
SEGMENTATION_SOURCES = (
    ("FACE_MAPS", "Face Maps", "Face maps (Blender < 4.0) or the INT attribute 'face_maps' they become in 4.0+"),
    ("ATTRIBUTE", "Face Attribute", "An INT face attribute (labels) or a BOOLEAN one (a region)"),
    ("MATERIAL", "Materials", "The material index of each face"),
    ("FACE_SETS", "Sculpt Face Sets", "Sculpt face sets ('.sculpt_face_set', Blender 3.5+)"),
    ("SELECTION", "Selected Faces", "The faces selected in edit mode, as a region"),
    ("VERTEX_GROUP", "Vertex Group", "A vertex group, as a region (faces whose vertices all weigh at least 0.5)"),
    ("COLOUR_REGIONS", "Colour Regions", "Regions of similar colour in the chosen colour source"),
    ("CURVE", "Curve Region", "The region a closed curve object drawn on the surface encloses (the smaller side), "
     "the rest unlabelled"),
)
COLOUR_SOURCES = (
    ("NONE", "None", "No colours"),
    ("ATTRIBUTE", "Colour Attribute", "A colour attribute (point or face corner, byte or float)"),
    ("IMAGE", "Image Texture", "An image sampled through the active UV map"),
)


class InputError(ValueError):
    """The chosen input cannot be read from this object; the message says why and what to do."""


# Reading -----------------------------------------------------------------------------------------------------------

def _get(collection, attribute, dtype, count, width=1):
    values = np.empty(count * width, dtype=dtype)
    collection.foreach_get(attribute, values)
    return values.reshape(count, width) if width > 1 else values


def read_mesh(obj):
    """MeshArrays of the base mesh of `obj`, triangulated through loop_triangles (object space)."""
    if obj is None or obj.type != 'MESH':
        raise InputError("segrefine needs a mesh object, not %s" % (obj.type if obj else "nothing"))
    mesh = obj.data
    if len(mesh.polygons) == 0:
        raise InputError("mesh %r has no faces" % mesh.name)
    mesh.calc_loop_triangles()
    triangle_count = len(mesh.loop_triangles)
    V = _get(mesh.vertices, "co", np.float32, len(mesh.vertices), 3).astype(np.float64)
    F = _get(mesh.loop_triangles, "vertices", np.int32, triangle_count, 3)
    triangle_loops = _get(mesh.loop_triangles, "loops", np.int32, triangle_count, 3)
    triangle_polygons = _get(mesh.loop_triangles, "polygon_index", np.int32, triangle_count)
    return pipeline.MeshArrays(V=V, F=F, triangle_polygons=triangle_polygons, triangle_loops=triangle_loops,
                               polygon_count=len(mesh.polygons))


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
    return _get(attribute.data, "value", np.int32, count)


def read_face_labels(obj, source, attribute_name="", vertex_group="", colour_source="NONE", colour_attribute="",
                     image=None, region_curve=None):
    """Per-polygon int32 labels of `obj` from `source` (one of SEGMENTATION_SOURCES); -1 = unlabelled."""
    mesh = obj.data
    count = len(mesh.polygons)
    if source == 'FACE_MAPS':
        layers = getattr(mesh, "face_maps", None)  # Blender < 4.0
        if layers is not None:
            if len(layers) == 0:
                raise InputError("object %r has no face maps assigned" % obj.name)
            return _get(layers[0].data, "value", np.int32, count)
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
        return _get(mesh.polygons, "material_index", np.int32, count)
    if source == 'FACE_SETS':
        attribute = mesh.attributes.get(".sculpt_face_set")
        if attribute is None:
            if bpy.app.version < (3, 5, 0):
                raise InputError("Blender %s keeps sculpt face sets where Python cannot read them (3.5+ can); use "
                                 "face maps, materials or a face attribute instead" % bpy.app.version_string)
            raise InputError("mesh %r has no sculpt face sets" % mesh.name)
        return _attribute_values(attribute, count)
    if source == 'SELECTION':
        if obj.mode == 'EDIT':
            obj.update_from_editmode()
        selected = np.zeros(count, dtype=bool)
        mesh.polygons.foreach_get("select", selected)
        if not selected.any():
            raise InputError("no face of %r is selected" % obj.name)
        return selected.astype(np.int32)
    if source == 'VERTEX_GROUP':
        group = obj.vertex_groups.get(vertex_group) if vertex_group else None
        if group is None:
            raise InputError("object %r has no vertex group %r" % (obj.name, vertex_group))
        weights = vertex_group_weights(obj, group.index)
        polygon_vertices = _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        polygon_starts = _get(mesh.polygons, "loop_start", np.int32, count)
        return pipeline.face_labels_from_vertex_weights(weights, polygon_vertices, polygon_starts)
    if source == 'COLOUR_REGIONS':
        colours = read_colours(obj, read_mesh(obj), colour_source, colour_attribute, image)
        if colours is None:
            raise InputError("colour regions need a colour source (a colour attribute or an image)")
        face_colours = face_colours_from(obj, colours)
        return pipeline.labels_from_colours(face_colours)
    if source == 'CURVE':
        return curve_region_labels(obj, region_curve)
    raise InputError("unknown segmentation source %r" % source)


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


def curve_region_labels(obj, curve_object):
    """Per-polygon labels of the region(s) that the splines of `curve_object` enclose on `obj`: 0 inside, -1 outside.
    Each spline is a closed loop (cyclic or not), mapped into obj's local space; several splines give the union."""
    if curve_object is None:
        raise InputError("choose a curve object that draws the region on the surface")
    if curve_object.type != 'CURVE':
        raise InputError("%r is a %s, not a curve object" % (curve_object.name, curve_object.type.lower()))
    if len(curve_object.data.splines) == 0:
        raise InputError("curve %r has no splines" % curve_object.name)
    arrays = read_mesh(obj)
    inside = np.zeros(len(arrays.F), dtype=bool)
    for index, points in enumerate(curve_loops(curve_object, obj.matrix_world.inverted())):
        try:
            inside |= pipeline.region_from_polyline(arrays.V, arrays.F, points) == 0
        except ValueError as error:
            raise InputError("curve %r, spline %d: %s" % (curve_object.name, index, error)) from error
    return pipeline.polygon_labels_from_triangles(np.where(inside, 0, -1), arrays.triangle_polygons,
                                                  pipeline.triangle_areas(arrays.V, arrays.F), arrays.polygon_count)


def vertex_group_weights(obj, group_index):
    """Weights (n,) of vertex group `group_index`, 0 where a vertex is not in it."""
    weights = np.zeros(len(obj.data.vertices))
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            if element.group == group_index:
                weights[vertex.index] = element.weight
    return weights


def face_colours_from(obj, colours):
    """Mean sRGB colour of each polygon from read_colours' result."""
    mesh = obj.data
    count = len(mesh.polygons)
    starts = _get(mesh.polygons, "loop_start", np.int32, count)
    if "vertex_colours" in colours:
        loop_vertices = _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        per_loop = colours["vertex_colours"][loop_vertices]
    else:
        per_loop = colours["loop_colours"]
    totals = np.diff(np.append(starts, len(mesh.loops)))
    return np.add.reduceat(per_loop, starts, axis=0) / totals[:, None]


def read_colours(obj, mesh_arrays, source, attribute_name="", image=None):
    """Colours for the core, sRGB 0-1: {"vertex_colours": (n, 3)} or {"corner_colours": (m, 3, 3), "loop_colours":
    (loops, 3)}; None when `source` is 'NONE'. Blender's colour attributes are scene-linear (byte ones are stored as
    sRGB bytes but read back linear), so both kinds go through the sRGB transfer function."""
    mesh = obj.data
    if source == 'NONE':
        return None
    if source == 'ATTRIBUTE':
        attribute = mesh.attributes.get(attribute_name) if attribute_name else None
        if attribute is None:
            raise InputError("mesh %r has no colour attribute %r" % (mesh.name, attribute_name))
        if attribute.data_type not in ('FLOAT_COLOR', 'BYTE_COLOR'):
            raise InputError("attribute %r is %s, not a colour attribute" % (attribute_name, attribute.data_type))
        if attribute.domain == 'POINT':
            linear = _get(attribute.data, "color", np.float32, len(mesh.vertices), 4)
            return {"vertex_colours": pipeline.srgb_from_linear(linear[:, :3])}
        if attribute.domain == 'CORNER':
            linear = _get(attribute.data, "color", np.float32, len(mesh.loops), 4)
            loop_colours = pipeline.srgb_from_linear(linear[:, :3])
            return {"corner_colours": loop_colours[mesh_arrays.triangle_loops], "loop_colours": loop_colours}
        raise InputError("colour attribute %r is on the %s domain; use a point or face corner one"
                         % (attribute_name, attribute.domain))
    if source == 'IMAGE':
        if image is None:
            raise InputError("choose an image texture")
        uv_layer = mesh.uv_layers.active
        if uv_layer is None:
            raise InputError("mesh %r has no UV map to sample image %r through" % (mesh.name, image.name))
        width, height = image.size
        if width == 0 or height == 0:
            raise InputError("image %r has no pixels (missing file?)" % image.name)
        channels = image.channels
        pixels = np.empty(width * height * channels, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        pixels = pixels.reshape(height, width, channels)
        uv = _get(uv_layer.data, "uv", np.float32, len(mesh.loops), 2)
        samples = pipeline.sample_image(pixels[:, :, :3] if channels >= 3 else np.repeat(pixels[:, :, :1], 3, 2), uv)
        # Byte images hold their colour space's encoded values; float images are scene-linear.
        colour_space = image.colorspace_settings.name
        if image.is_float or colour_space in ("Linear", "Linear Rec.709", "Linear CIE-XYZ D65", "scene_linear"):
            samples = pipeline.srgb_from_linear(samples)
        loop_colours = np.clip(samples, 0.0, 1.0)
        return {"corner_colours": loop_colours[mesh_arrays.triangle_loops], "loop_colours": loop_colours}
    raise InputError("unknown colour source %r" % source)


# Writing -----------------------------------------------------------------------------------------------------------

def output_name(obj):
    return "%s_segrefine" % obj.name


def find_outputs(obj):
    """Earlier outputs of `obj`: (curve objects, vertex groups, face attribute or None)."""
    curve_objects = [candidate for candidate in bpy.data.objects
                     if candidate.get(OUTPUT_TAG) == obj.name and candidate.parent == obj]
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


def mean_edge_length(mesh_arrays):
    V, F = mesh_arrays.V, mesh_arrays.F
    return float(np.mean(np.linalg.norm(V[F] - V[np.roll(F, 1, axis=1)], axis=2)))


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
    material = bpy.data.materials.new(name)
    material.diffuse_color = (*colour, 1.0)
    material.use_nodes = True
    principled = material.node_tree.nodes.get("Principled BSDF")
    if principled is not None:
        principled.inputs["Base Color"].default_value = (*colour, 1.0)
    return material


def write_outputs(obj, mesh_arrays, result, curve_thickness=0.15, colour=(0.05, 0.25, 1.0)):
    """Replace `obj`'s earlier outputs with the outputs of `result` (pipeline.RefineResult). All or nothing: if
    building fails half-way, what was built is removed again and the old outputs stay."""
    created = []
    mesh = obj.data
    try:
        name = output_name(obj)
        curve = build_curve_data(name, result.curves, curve_thickness * mean_edge_length(mesh_arrays))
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
    curve_object[OUTPUT_TAG] = obj.name
    curve_object.parent = obj
    curve_object.matrix_parent_inverse.identity()
    curve_object.name = name
    curve.name = name
    material.name = name
    for collection in (obj.users_collection or (bpy.context.scene.collection,)):
        collection.objects.link(curve_object)
    active_index = obj.vertex_groups.active_index
    labels = np.asarray(result.vertex_labels)
    for label in np.unique(labels[labels >= 0]):
        group = obj.vertex_groups.new(name="%s%d" % (GROUP_PREFIX, label))
        group.add(np.flatnonzero(labels == label).tolist(), 1.0, 'REPLACE')
    if active_index >= 0:
        obj.vertex_groups.active_index = active_index
    active_attribute = mesh.attributes.active_index if hasattr(mesh.attributes, "active_index") else None
    attribute = mesh.attributes.new(LABEL_ATTRIBUTE, 'INT', 'FACE')
    attribute.data.foreach_set("value", np.ascontiguousarray(result.polygon_labels, dtype=np.int32))
    if active_attribute is not None:
        mesh.attributes.active_index = active_attribute
    mesh.update()
    return curve_object


def world_points(curve_object):
    """World-space points of every spline of a curve object (tests and reports)."""
    matrix = np.array(curve_object.matrix_world)
    points = []
    for spline in curve_object.data.splines:
        co = _get(spline.points, "co", np.float32, len(spline.points), 4).astype(np.float64)
        co[:, 3] = 1.0
        points.append((co @ matrix.T)[:, :3])
    return np.concatenate(points) if points else np.zeros((0, 3))
