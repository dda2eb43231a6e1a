# SPDX-License-Identifier: GPL-3.0-or-later
"""A Blender mesh object as numpy arrays (pipeline.MeshArrays), and what keeps it from being refined.

Which mesh (MESH_SOURCES): by default the evaluated mesh, modifiers applied (what the viewport shows), or the base
mesh (`obj.data`). Both are read through `readable_mesh`, which takes Edit Mode's current state (Blender keeps it in
a BMesh that `obj.data` does not show until the mode changes).
"""
import contextlib

import bpy
import numpy as np

from . import mesh_check, pipeline

MESH_SOURCES = (
    ("EVALUATED", "Evaluated", "The mesh the viewport shows: the object's modifiers applied (curves follow the "
     "modified surface)"),
    ("BASE", "Base Mesh", "The object's own mesh, without its modifiers"),
)


class InputError(ValueError):
    """The chosen input cannot be read from this object; the message says why and what to do."""


def get_array(collection, attribute, dtype, count, width=1):
    """`attribute` of the `count` items of a bpy collection as a numpy array ((count, width) when width > 1)."""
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
    return bool((get_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
                 == get_array(base.loops, "vertex_index", np.int32, len(base.loops))).all())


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
    V = get_array(mesh.vertices, "co", np.float32, len(mesh.vertices), 3).astype(np.float64)
    F = get_array(mesh.loop_triangles, "vertices", np.int32, triangle_count, 3)
    triangle_loops = get_array(mesh.loop_triangles, "loops", np.int32, triangle_count, 3)
    triangle_polygons = get_array(mesh.loop_triangles, "polygon_index", np.int32, triangle_count)
    evaluated = source == 'EVALUATED'
    base_topology = _same_topology(obj, mesh) if evaluated else True
    where = "" if base_topology else " of the evaluated mesh (modifiers %s)" % ", ".join(active_modifiers(obj))
    try:
        F, triangle_loops = mesh_check.repair_triangulation(
            V, F, triangle_polygons, triangle_loops, get_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops)),
            get_array(mesh.polygons, "loop_start", np.int32, len(mesh.polygons)),
            get_array(mesh.edges, "vertices", np.int32, len(mesh.edges), 2))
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
    totals = get_array(mesh.polygons, "loop_total", np.int32, len(mesh.polygons))
    loop_edges = get_array(mesh.loops, "edge_index", np.int32, len(mesh.loops))
    loop_vertices = get_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
    chosen_loops = np.repeat(polygon_select, totals)
    edge_select[loop_edges[chosen_loops]] = True
    vertex_select[loop_vertices[chosen_loops]] = True
    edge_vertices = get_array(mesh.edges, "vertices", np.int32, len(mesh.edges), 2)
    vertex_select[edge_vertices[edge_select].ravel()] = True
    mesh.polygons.foreach_set("select", polygon_select)
    mesh.edges.foreach_set("select", edge_select)
    mesh.vertices.foreach_set("select", vertex_select)
    mesh.update()
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
