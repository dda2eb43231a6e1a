# SPDX-License-Identifier: GPL-3.0-or-later
"""The operator `segrefine.cut`: refine the active mesh as Refine does (the panel's settings, the same curves), cut it
along the refined curves (the core's cut, docs/cut.md) and create new objects; the input object is never modified.

Modes:
- OBJECTS: one mesh object per segment, "OBJ_<label>" ("OBJ_unlabelled" for -1), with OBJ's transform, materials,
  UV maps, colour attributes and vertex groups (interpolated onto the new vertices, per-corner data inside each
  face, so existing seams stay split);
- MESH: one object "OBJ_cut" with the whole cut mesh, the new edges along the curves marked as UV seams (and sharp
  on request), the segments as sculpt face sets (Blender 3.5+) and as the INT face attribute "segrefine_segment".
Polygons no curve reaches keep their corners (quads stay quads); the others become the cut's triangles.
"""
import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty

from . import jobs, label_input, native, operator_utils, outputs, pipeline, properties, refine_modal
from .mesh_input import get_array

MODES = (
    ("OBJECTS", "Separate Objects", "One new mesh object per segment"),
    ("MESH", "Cut Mesh", "One new mesh object, the curves as UV seams, the segments as face sets and an attribute"),
)
SEGMENT_ATTRIBUTE = "segrefine_segment"
FACE_SET_ATTRIBUTE = ".sculpt_face_set"
SOURCE_TAG = "segrefine_cut_source"


class CutMesh:
    """The cut of a Blender mesh as polygons, with what every output vertex and corner comes from.

    V (n', 3) object-space positions; polygon_sizes, polygon_vertices (the loops, concatenated); polygon_sources
    (the input polygon of each output polygon, for materials and smoothing); polygon_labels (user label values);
    vertex_sources / vertex_weights (n', 3): input vertices and weights; corner_loops / corner_weights (loops', 3):
    input loops and weights; curve_edges (k, 2) vertex pairs along the curves."""

    def __init__(self, mesh_arrays, result, loop_starts, loop_vertices):
        cut_function = native.require("cut")
        curves = [dict(curve, segments=tuple(int(x) for x in pipeline.user_values(
            np.asarray(curve["segments"]), result.label_values))) for curve in result.curves]
        # The core takes used vertices only (loose ones are dropped, as the refinement drops them); renumbering in
        # order keeps its edge numbering and the direction of every edge, so the curves' edges and t still apply.
        used = np.unique(mesh_arrays.F)
        renumber = np.full(len(mesh_arrays.V), -1, dtype=np.int64)
        renumber[used] = np.arange(len(used))
        cut = cut_function(np.ascontiguousarray(np.asarray(mesh_arrays.V, dtype=np.float64)[used]),
                           np.ascontiguousarray(renumber[mesh_arrays.F], dtype=np.int32), curves,
                           np.ascontiguousarray(np.asarray(result.vertex_labels)[used], dtype=np.int32))
        F, parents, labels = cut["F"], cut["face_parents"], cut["face_labels"]
        triangle_count, polygon_count = len(mesh_arrays.F), mesh_arrays.polygon_count
        # A polygon stays as it is when each of its triangles is copied unchanged and all carry one label.
        children = np.bincount(parents, minlength=triangle_count)
        unchanged = np.zeros(triangle_count, dtype=bool)
        single = children[parents] == 1
        unchanged[parents[single]] = np.all(F[single] == mesh_arrays.F[parents[single]], axis=1)
        triangle_label = np.zeros(triangle_count, dtype=np.int64)
        triangle_label[parents] = labels
        polygon_of_triangle = mesh_arrays.triangle_polygons
        kept = np.ones(polygon_count, dtype=bool)
        np.logical_and.at(kept, polygon_of_triangle, unchanged)
        lowest = np.full(polygon_count, np.iinfo(np.int64).max)
        highest = np.full(polygon_count, np.iinfo(np.int64).min)
        np.minimum.at(lowest, polygon_of_triangle, triangle_label)
        np.maximum.at(highest, polygon_of_triangle, triangle_label)
        kept &= lowest == highest

        # Output polygons in input polygon order: a kept polygon, or the cut's triangles of a changed one.
        face_polygon = polygon_of_triangle[parents]
        triangles = np.flatnonzero(~kept[face_polygon])
        kept_polygons = np.flatnonzero(kept)
        order_key = np.concatenate([kept_polygons, face_polygon[triangles]])
        order = np.argsort(order_key, kind="stable")
        is_kept = np.concatenate([np.ones(len(kept_polygons), bool), np.zeros(len(triangles), bool)])[order]
        index = np.concatenate([kept_polygons, triangles])[order]
        loop_totals = np.diff(np.append(loop_starts, len(loop_vertices)))
        sizes, vertices, corner_loops, corner_weights, sources, polygon_labels = [], [], [], [], [], []
        for kept_one, i in zip(is_kept, index):
            if kept_one:
                loops = np.arange(loop_starts[i], loop_starts[i] + loop_totals[i])
                sizes.append(len(loops))
                vertices.append(renumber[loop_vertices[loops]])
                corner_loops.append(np.repeat(loops[:, None], 3, axis=1))
                corner_weights.append(np.tile([1.0, 0.0, 0.0], (len(loops), 1)))
                sources.append(i)
                polygon_labels.append(lowest[i])
            else:
                sizes.append(3)
                vertices.append(F[i])
                corner_loops.append(np.tile(mesh_arrays.triangle_loops[parents[i]], (3, 1)))
                corner_weights.append(cut["corner_barycentric"][i])
                sources.append(face_polygon[i])
                polygon_labels.append(labels[i])
        self.V = cut["V"]
        self.polygon_sizes = np.asarray(sizes, dtype=np.int32)
        self.polygon_vertices = np.concatenate(vertices).astype(np.int32)
        self.corner_loops = np.concatenate(corner_loops).astype(np.int64)
        self.corner_weights = np.concatenate(corner_weights)
        self.polygon_sources = np.asarray(sources, dtype=np.int64)
        self.polygon_labels = np.asarray(polygon_labels, dtype=np.int32)
        self.vertex_sources = used[cut["origin_vertices"]]  # Blender's vertex ids
        self.vertex_weights = cut["origin_weights"]
        self.curve_edges = cut["curve_edges"]

    def point_values(self, values):
        """Per-vertex values (n, ...) of the input on the output vertices (n', ...)."""
        weights = self.vertex_weights.reshape(self.vertex_weights.shape + (1,) * (values.ndim - 1))
        return (weights * values[self.vertex_sources]).sum(axis=1)

    def corner_values(self, values):
        """Per-loop values (loops, ...) of the input on the output loops."""
        weights = self.corner_weights.reshape(self.corner_weights.shape + (1,) * (values.ndim - 1))
        return (weights * values[self.corner_loops]).sum(axis=1)


def read_attributes(obj):
    """What the outputs inherit from `obj`: UV maps, colour attributes, vertex groups (as arrays)."""
    mesh = obj.data
    loops, points = len(mesh.loops), len(mesh.vertices)
    uv_maps = [(layer.name, get_array(layer.data, "uv", np.float32, loops, 2).astype(np.float64))
               for layer in mesh.uv_layers]
    colours = []
    for attribute in getattr(mesh, "color_attributes", ()):
        if attribute.domain in ('POINT', 'CORNER'):
            count = points if attribute.domain == 'POINT' else loops
            colours.append((attribute.name, attribute.data_type, attribute.domain,
                            get_array(attribute.data, "color", np.float32, count, 4).astype(np.float64)))
    groups = [(group.name, label_input.vertex_group_weights(obj, group.index)) for group in obj.vertex_groups
              if not group.name.startswith(outputs.GROUP_PREFIX)]
    return {"uv_maps": uv_maps, "colours": colours, "groups": groups,
            "active_uv": mesh.uv_layers.active_index if len(mesh.uv_layers) else -1}


def fan_vertices(loop_vertices, sizes):
    """(used, local): one output vertex per fan of polygons around each input vertex (a part pinched at a vertex,
    where two curves pass through it, gets that vertex once per fan, so it is a manifold mesh); used[i] is the input
    vertex behind output vertex i, local[l] the output vertex of loop l."""
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    polygon = np.repeat(np.arange(len(sizes)), sizes)
    position = np.arange(len(loop_vertices)) - starts[polygon]
    following = starts[polygon] + (position + 1) % np.asarray(sizes)[polygon]
    ends = np.sort(np.column_stack([loop_vertices, loop_vertices[following]]), axis=1)
    order = np.lexsort((ends[:, 1], ends[:, 0]))
    parent = list(range(len(loop_vertices)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    shared = np.flatnonzero(np.all(ends[order[1:]] == ends[order[:-1]], axis=1))
    for a, b in zip(order[shared].tolist(), order[shared + 1].tolist()):
        for x in (a, following[a]):  # the loops of polygon a's edge, each joined to b's loop at the same vertex
            y = b if loop_vertices[b] == loop_vertices[x] else following[b]
            parent[find(x)] = find(int(y))
    roots = np.array([find(x) for x in range(len(loop_vertices))], dtype=np.int64)
    _, first, local = np.unique(roots, return_index=True, return_inverse=True)
    return loop_vertices[first], local.ravel()


def build_object(name, source, cut, polygons, attributes, mode, mark_sharp, created):
    """A new object (linked next to `source`) with the output polygons `polygons` of `cut`."""
    starts = np.concatenate([[0], np.cumsum(cut.polygon_sizes)])
    loops = np.concatenate([np.arange(starts[p], starts[p + 1]) for p in polygons]) if len(polygons) else \
        np.zeros(0, np.int64)
    sizes = cut.polygon_sizes[polygons]
    used, local = fan_vertices(cut.polygon_vertices[loops], sizes)
    faces = np.split(local, np.cumsum(sizes)[:-1]) if len(sizes) else []
    mesh = bpy.data.meshes.new(name)
    created.append((bpy.data.meshes, mesh))
    mesh.from_pydata(cut.V[used].tolist(), [], [face.tolist() for face in faces])
    source_mesh = source.data
    for material in source_mesh.materials:
        mesh.materials.append(material)
    polygon_sources = cut.polygon_sources[polygons]
    material_index = get_array(source_mesh.polygons, "material_index", np.int32, len(source_mesh.polygons))
    smooth = np.zeros(len(source_mesh.polygons), dtype=bool)
    source_mesh.polygons.foreach_get("use_smooth", smooth)
    mesh.polygons.foreach_set("material_index", material_index[polygon_sources])
    mesh.polygons.foreach_set("use_smooth", smooth[polygon_sources])
    for uv_name, values in attributes["uv_maps"]:
        layer = mesh.uv_layers.new(name=uv_name)
        layer.data.foreach_set("uv", cut.corner_values(values)[loops].astype(np.float32).ravel())
    if attributes["active_uv"] >= 0 and len(mesh.uv_layers):
        mesh.uv_layers.active_index = attributes["active_uv"]
    for colour_name, data_type, domain, values in attributes["colours"]:
        attribute = mesh.color_attributes.new(colour_name, data_type, domain)
        new_values = cut.point_values(values)[used] if domain == 'POINT' else cut.corner_values(values)[loops]
        attribute.data.foreach_set("color", new_values.astype(np.float32).ravel())
    labels = cut.polygon_labels[polygons]
    segment = mesh.attributes.new(SEGMENT_ATTRIBUTE, 'INT', 'FACE')
    segment.data.foreach_set("value", labels)
    if mode == 'MESH':
        if bpy.app.version >= (3, 5, 0):
            face_sets = mesh.attributes.new(FACE_SET_ATTRIBUTE, 'INT', 'FACE')
            face_sets.data.foreach_set("value", (np.searchsorted(np.unique(labels), labels) + 1).astype(np.int32))
        edge_vertices = get_array(mesh.edges, "vertices", np.int32, len(mesh.edges), 2)
        global_edges = np.sort(used[edge_vertices], axis=1)
        curve = {tuple(edge) for edge in cut.curve_edges.tolist()}
        on_curve = np.array([tuple(edge) in curve for edge in global_edges.tolist()], dtype=bool)
        mesh.edges.foreach_set("use_seam", on_curve)
        if mark_sharp:
            mesh.edges.foreach_set("use_edge_sharp", on_curve)
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    created.append((bpy.data.objects, obj))
    obj.matrix_world = source.matrix_world.copy()
    obj[SOURCE_TAG] = source.name
    for group_name, weights in attributes["groups"]:
        new_weights = cut.point_values(weights)[used]
        group = obj.vertex_groups.new(name=group_name)
        for vertex in np.flatnonzero(new_weights > 0):
            group.add([int(vertex)], float(new_weights[vertex]), 'REPLACE')
    for collection in (source.users_collection or (bpy.context.scene.collection,)):
        collection.objects.link(obj)
    return obj


def cut_object(obj, settings, mode='OBJECTS', mark_sharp=False, progress=None):
    """Refine `obj`'s base mesh (modifiers not applied: the outputs inherit its attributes) with `settings` (a
    properties.settings_dict), cut it and create the new objects (all or none). Returns them."""
    job = jobs.Job(obj, dict(settings, mesh_source='BASE'))
    job.run(progress)
    mesh = obj.data
    loop_starts = get_array(mesh.polygons, "loop_start", np.int64, len(mesh.polygons))
    loop_vertices = get_array(mesh.loops, "vertex_index", np.int64, len(mesh.loops))
    cut = CutMesh(job.mesh, job.result, loop_starts, loop_vertices)
    attributes = read_attributes(obj)
    created = []
    try:
        if mode == 'MESH':
            objects = [build_object("%s_cut" % obj.name, obj, cut, np.arange(len(cut.polygon_sizes)), attributes,
                                    mode, mark_sharp, created)]
        else:
            objects = []
            for label in np.unique(cut.polygon_labels):
                name = "%s_%s" % (obj.name, "unlabelled" if label == -1 else label)
                objects.append(build_object(name, obj, cut, np.flatnonzero(cut.polygon_labels == label), attributes,
                                            mode, mark_sharp, created))
    except Exception:
        for collection, datablock in reversed(created):
            collection.remove(datablock)
        raise
    return objects


class SEGREFINE_OT_cut(bpy.types.Operator):
    bl_idname = "segrefine.cut"
    bl_label = "Cut Along Curves"
    bl_description = ("Refine the active mesh with the panel's settings and cut it along the refined curves into new "
                      "objects (one per segment) or one cut mesh with seams and face sets; the input is not changed")
    bl_options = {'REGISTER', 'UNDO'}

    mode: EnumProperty(name="Mode", description="What to create", items=MODES, default='OBJECTS')
    mark_sharp: BoolProperty(name="Mark Sharp", description="MESH mode: also mark the new edges sharp", default=False)

    @classmethod
    def poll(cls, context):
        if not operator_utils.poll_active_mesh(cls, context, ('OBJECT',)):
            return False
        if refine_modal.modal_state["running"]:
            cls.poll_message_set("A refinement is running")
            return False
        return True

    def execute(self, context):
        settings = properties.settings_dict(context.scene.segrefine)
        obj = context.active_object
        progress = jobs.printing_progress(obj.name) if bpy.app.background else None
        try:
            objects = cut_object(obj, settings, self.mode, self.mark_sharp, progress)
        except native.cancelled_exception():
            self.report({'WARNING'}, "segrefine: cancelled")
            return {'CANCELLED'}
        except (ValueError, native.NativeModuleError, RuntimeError) as error:
            text = str(error)
            self.report({'ERROR'}, text if text.startswith("segrefine") else "segrefine: %s: %s" % (obj.name, text))
            return {'CANCELLED'}
        self.report({'INFO'}, "segrefine: %s cut into %s" % (obj.name, ", ".join(o.name for o in objects)))
        return {'FINISHED'}


classes = (SEGREFINE_OT_cut,)

register, unregister = bpy.utils.register_classes_factory(classes)
