# SPDX-License-Identifier: GPL-3.0-or-later
"""Generated test objects and a snapshot of the scene for "nothing changed" checks."""
import hashlib
import math

import bmesh
import bpy
import numpy as np


def link(obj):
    """Link `obj` to the scene, selected and active, the rest deselected (as Blender's Add menu leaves it)."""
    bpy.context.scene.collection.objects.link(obj)
    for other in bpy.context.view_layer.objects:
        if other is not None:  # objects just removed from bpy.data stay listed as None until the layer updates
            other.select_set(False)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def grid_object(name="Grid", segments=8, wave=0.2):
    """A wavy quad grid on [-1, 1]^2 (non-planar quads: triangulation matters), with a UV map."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_grid(bm, x_segments=segments, y_segments=segments, size=1.0, calc_uvs=True)
    for vertex in bm.verts:
        vertex.co.z = wave * math.sin(2.0 * vertex.co.x) * math.cos(1.5 * vertex.co.y)
    bm.to_mesh(mesh)
    bm.free()
    return link(bpy.data.objects.new(name, mesh))


def sphere_object(name="Sphere", subdivisions=3, radius=1.0):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    kwargs = {"radius": radius} if bpy.app.version >= (3, 0, 0) else {"diameter": radius}
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, **kwargs)
    bm.to_mesh(mesh)
    bm.free()
    return link(bpy.data.objects.new(name, mesh))


def polygon_centres(obj):
    mesh = obj.data
    centres = np.empty(len(mesh.polygons) * 3, dtype=np.float32)
    mesh.polygons.foreach_get("center", centres)
    return centres.reshape(-1, 3)


def set_face_int_attribute(obj, name, values, data_type='INT'):
    attribute = obj.data.attributes.new(name, data_type, 'FACE')
    attribute.data.foreach_set("value", np.asarray(values, dtype=bool if data_type == 'BOOLEAN' else np.int32))
    return attribute


def snapshot():
    """Everything a run may not change when it fails or is cancelled."""
    state = {"active": getattr(bpy.context.view_layer.objects.active, "name", None)}
    for kind in ("objects", "meshes", "curves", "materials", "images", "collections"):
        state[kind] = sorted(datablock.name for datablock in getattr(bpy.data, kind))
    for obj in bpy.data.objects:
        state["object " + obj.name] = (
            tuple(tuple(round(x, 9) for x in row) for row in obj.matrix_world), getattr(obj.parent, "name", None),
            obj.select_get(), tuple(group.name for group in obj.vertex_groups), obj.vertex_groups.active_index,
            obj.mode)
        if obj.type == 'MESH':
            mesh = obj.data
            co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
            mesh.vertices.foreach_get("co", co)
            state["mesh " + mesh.name] = (tuple(sorted(a.name for a in mesh.attributes)),
                                          hashlib.sha1(co.tobytes()).hexdigest(), len(mesh.polygons))
    return state
