# SPDX-License-Identifier: GPL-3.0-or-later
"""bpy <-> numpy: read meshes, segmentations and colours from Blender objects, write the refined outputs.

Which mesh (MESH_SOURCES): by default the evaluated mesh, modifiers applied (what the viewport shows), or the base
mesh (`obj.data`). Both are read through `readable_mesh`, which takes Edit Mode's current state (Blender keeps it in
a BMesh that `obj.data` does not show until the mode changes). The curves lie on the mesh that was refined. The face
attribute and vertex groups belong to the base mesh: when modifiers keep the topology (deform modifiers) they are
copied one to one, when they change it (subdivision, decimate, remesh) each base polygon takes the refined label of
the evaluated surface nearest to its centre, each base vertex that of the nearest evaluated vertex.

Outputs of a run on object OBJ (all new data; earlier outputs of OBJ are replaced):
- curve object and curve data "OBJ_segrefine" (one POLY spline per boundary curve, object-space points, parented to
  OBJ with an identity parent inverse so it follows OBJ's transform), with a bevel and the material "OBJ_segrefine";
  it refers to OBJ by reference (OUTPUT_TAG), so renaming OBJ keeps it OBJ's, and keeps the run's results;
- vertex groups "segrefine_<label>" on OBJ, one per refined segment (weight 1);
- the INT face attribute "segrefine_labels" on OBJ's mesh (refined label of each polygon).
Nothing else of the scene changes: active object, selection, active vertex group and attribute are kept.
"""
import contextlib
import json

import bpy
import numpy as np

from . import mesh_check, pipeline

LABEL_ATTRIBUTE = "segrefine_labels"
GROUP_PREFIX = "segrefine_"
OUTPUT_TAG = "segrefine_source"  # on the curve object: its source object (a reference, not a name)
MESH_TAG = "segrefine_mesh"  # on the curve object: which mesh the run refined (mesh_description)
RESULTS_TAG = "segrefine_results"  # on the curve object: the run's results.summarise, as JSON
# Output curves in a light blue; the live preview in magenta, apart from the selection's orange and the outputs.
CURVE_COLOUR = (0.1, 0.5, 1.0)
PREVIEW_COLOUR = (1.0, 0.15, 0.85)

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
MESH_SOURCES = (
    ("EVALUATED", "Evaluated", "The mesh the viewport shows: the object's modifiers applied (curves follow the "
     "modified surface)"),
    ("BASE", "Base Mesh", "The object's own mesh, without its modifiers"),
)
COLOUR_SOURCES = (
    ("NONE", "None", "No colours"),
    ("ATTRIBUTE", "Attribute", "A colour attribute (point or face corner, byte or float)"),
    ("IMAGE", "Image", "An image texture sampled through the active UV map"),
)


class InputError(ValueError):
    """The chosen input cannot be read from this object; the message says why and what to do."""


# Reading -----------------------------------------------------------------------------------------------------------

def _get(collection, attribute, dtype, count, width=1):
    if len(collection) != count:  # foreach_get would leave the rest of the array as it found it
        raise InputError("expected %d values of %r, the mesh holds %d (is it being edited?)"
                         % (count, attribute, len(collection)))
    values = np.empty(count * width, dtype=dtype)
    collection.foreach_get(attribute, values)
    return values.reshape(count, width) if width > 1 else values


@contextlib.contextmanager
def readable_mesh(obj, source='BASE'):
    """The Blender mesh to read `obj` from, valid inside the `with` block: `obj.data` in Object Mode, else a copy that
    holds Edit Mode's current state (edits, attributes, colours, materials), or the evaluated mesh with the
    object's viewport modifiers applied (`source` 'EVALUATED'). Nothing of `obj` changes."""
    if obj is None or obj.type != 'MESH':
        raise InputError("segrefine needs a mesh object, not %s" % (obj.type if obj else "nothing"))
    if obj.mode == 'EDIT':
        obj.update_from_editmode()
    depsgraph = bpy.context.evaluated_depsgraph_get() if source == 'EVALUATED' else None
    owner = obj.evaluated_get(depsgraph) if depsgraph is not None else obj
    if owner.is_evaluated:  # not so for an object outside the view layer: it has no evaluated mesh
        mesh = owner.to_mesh(preserve_all_data_layers=True, depsgraph=depsgraph)
    elif obj.mode == 'EDIT':
        mesh = obj.to_mesh()
    else:
        yield obj.data
        return
    try:
        yield mesh
    finally:
        owner.to_mesh_clear()


def active_modifiers(obj):
    """Names of the modifiers that shape what the viewport shows (in Edit Mode: those shown there)."""
    in_edit_mode = obj.mode == 'EDIT'
    return tuple(modifier.name for modifier in obj.modifiers
                 if modifier.show_viewport and (modifier.show_in_editmode or not in_edit_mode))


def _same_topology(obj, mesh):
    base = obj.data
    if mesh is base:
        return True
    if (len(mesh.vertices), len(mesh.polygons), len(mesh.loops)) != (len(base.vertices), len(base.polygons),
                                                                      len(base.loops)):
        return False
    return bool((_get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
                 == _get(base.loops, "vertex_index", np.int32, len(base.loops))).all())


def read_mesh(obj, mesh=None, source='BASE'):
    """MeshArrays of `obj` (its base mesh, or `mesh` read through readable_mesh with that `source`), triangulated
    through loop_triangles (object space), with the polygons that this triangulation alone makes unusable split
    again (mesh_check.repair_triangulation; a MeshError names what cannot be refined)."""
    if mesh is None:
        with readable_mesh(obj, source) as mesh:
            return read_mesh(obj, mesh, source)
    if len(mesh.polygons) == 0:
        raise InputError("mesh %r has no faces" % obj.data.name)
    mesh.calc_loop_triangles()
    triangle_count = len(mesh.loop_triangles)
    V = _get(mesh.vertices, "co", np.float32, len(mesh.vertices), 3).astype(np.float64)
    F = _get(mesh.loop_triangles, "vertices", np.int32, triangle_count, 3)
    triangle_loops = _get(mesh.loop_triangles, "loops", np.int32, triangle_count, 3)
    triangle_polygons = _get(mesh.loop_triangles, "polygon_index", np.int32, triangle_count)
    evaluated = source == 'EVALUATED'
    base_topology = _same_topology(obj, mesh) if evaluated else True
    where = "" if base_topology else " of the evaluated mesh (modifiers %s)" % ", ".join(active_modifiers(obj))
    try:
        F, triangle_loops = mesh_check.repair_triangulation(
            V, F, triangle_polygons, triangle_loops, _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops)),
            _get(mesh.polygons, "loop_start", np.int32, len(mesh.polygons)),
            _get(mesh.edges, "vertices", np.int32, len(mesh.edges), 2))
    except mesh_check.MeshError as error:
        message = str(error).replace(" (", where + " (", 1) if where else str(error)
        raise mesh_check.MeshError(message + "; the panel's Select Problems selects them", error.polygons,
                                   error.edges, error.vertices) from error
    return pipeline.MeshArrays(V=V, F=F, triangle_polygons=triangle_polygons, triangle_loops=triangle_loops,
                               polygon_count=len(mesh.polygons), source="evaluated" if evaluated else "base",
                               base_topology=base_topology, modifiers=active_modifiers(obj) if evaluated else ())


def mesh_description(mesh_arrays):
    """Which mesh a run refined, in a few words for the result line and the panel."""
    if mesh_arrays.source != "evaluated":
        return "base mesh"
    if not mesh_arrays.modifiers:
        return "evaluated mesh (no modifiers)"
    return "evaluated mesh (%s%s)" % (", ".join(mesh_arrays.modifiers),
                                      "" if mesh_arrays.base_topology else "; labels mapped to the base mesh")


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
        polygon_vertices = _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        polygon_starts = _get(mesh.polygons, "loop_start", np.int32, count)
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


def face_colours_from(obj, colours, mesh=None):
    """Mean sRGB colour of each polygon of `mesh` (default: obj.data) from read_colours' result."""
    mesh = obj.data if mesh is None else mesh
    count = len(mesh.polygons)
    starts = _get(mesh.polygons, "loop_start", np.int32, count)
    if "vertex_colours" in colours:
        loop_vertices = _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        per_loop = colours["vertex_colours"][loop_vertices]
    else:
        per_loop = colours["loop_colours"]
    totals = np.diff(np.append(starts, len(mesh.loops)))
    return np.add.reduceat(per_loop, starts, axis=0) / totals[:, None]


def read_colours(obj, mesh_arrays, source, attribute_name="", image=None, mesh=None):
    """Colours for the core, sRGB 0-1: {"vertex_colours": (n, 3)} or {"corner_colours": (m, 3, 3), "loop_colours":
    (loops, 3)}; None when `source` is 'NONE'. Blender's colour attributes are scene-linear (byte ones are stored as
    sRGB bytes but read back linear), so both kinds go through the sRGB transfer function. Read from `mesh` (see
    readable_mesh; default: the base mesh, Edit Mode's state included), which `mesh_arrays` was read from."""
    if source == 'NONE':
        return None
    if mesh is None:
        with readable_mesh(obj) as mesh:
            return read_colours(obj, mesh_arrays, source, attribute_name, image, mesh)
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
    centres = _get(mesh.polygons, "center", np.float32, len(mesh.polygons), 3)
    polygon_labels = np.array([triangle_labels[tree.find_nearest(centre)[2]] for centre in centres.tolist()],
                              dtype=np.int32)
    kd = KDTree(len(mesh_arrays.V))
    for index, point in enumerate(mesh_arrays.V.tolist()):
        kd.insert(point, index)
    kd.balance()
    co = _get(mesh.vertices, "co", np.float32, len(mesh.vertices), 3)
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
        co = _get(spline.points, "co", np.float32, len(spline.points), 4).astype(np.float64)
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


def mesh_problem(obj, source='BASE'):
    """(MeshError or None, MeshArrays or None): what keeps `obj` (read from `source`) from being refined."""
    try:
        return None, read_mesh(obj, source=source)
    except mesh_check.MeshError as error:
        with readable_mesh(obj, source) as mesh:
            error.base_topology = source != 'EVALUATED' or _same_topology(obj, mesh)
        return error, None


def select_elements(obj, polygons=(), edges=(), vertices=()):
    """Select exactly these polygons, edges and vertices of obj's base mesh (with the edges and vertices of the
    polygons and the vertices of the edges, as Edit Mode does), leaving obj in Edit Mode to show them."""
    if obj.mode == 'EDIT':
        bpy.ops.object.mode_set(mode='OBJECT')
    mesh = obj.data
    polygon_select = np.zeros(len(mesh.polygons), dtype=bool)
    polygon_select[list(polygons)] = True
    edge_select = np.zeros(len(mesh.edges), dtype=bool)
    edge_select[list(edges)] = True
    vertex_select = np.zeros(len(mesh.vertices), dtype=bool)
    vertex_select[list(vertices)] = True
    totals = _get(mesh.polygons, "loop_total", np.int32, len(mesh.polygons))
    loop_edges = _get(mesh.loops, "edge_index", np.int32, len(mesh.loops))
    loop_vertices = _get(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
    chosen_loops = np.repeat(polygon_select, totals)
    edge_select[loop_edges[chosen_loops]] = True
    vertex_select[loop_vertices[chosen_loops]] = True
    edge_vertices = _get(mesh.edges, "vertices", np.int32, len(mesh.edges), 2)
    vertex_select[edge_vertices[edge_select].ravel()] = True
    mesh.polygons.foreach_set("select", polygon_select)
    mesh.edges.foreach_set("select", edge_select)
    mesh.vertices.foreach_set("select", vertex_select)
    mesh.update()
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
