# SPDX-License-Identifier: GPL-3.0-or-later
"""A texture given as an image and UVs gives the same curves as the equivalent per-corner colours.

A UV sphere (its UV map squeezed into v in [0.1, 0.9] so that the image's repeat never blends its top and bottom rows)
is painted through an image in two colours with a wavy boundary v = b(u). The same cap is refined with the colour
criterion twice: once with the colours read by the add-on's IMAGE source (colour_input.read_colours: bilinear samples
at the corners), once with per-corner colours computed analytically from the painting rule at the corner UVs. The
image is coarse (64 texels a side, about one and a half per mesh edge), so the bilinear samples of corners within a
texel of the boundary blend the two colours (about 2 % of the corners here) where the analytic ones do not; still the
curves must agree to a tenth of an edge (measured: 0.05 edge), and the face labels away from the boundary.
"""
import math
import time

import bmesh
import bpy
import numpy as np
from helpers import link

SIZE = 64
# Byte (sRGB) image: values on the 1/255 grid are stored exactly.
RED = np.array([204, 38, 38]) / 255.0
GREEN = np.array([38, 153, 51]) / 255.0


def boundary(u):
    """The colour boundary in texture space: red above v = b(u) (periodic in u: no jump at the seam)."""
    return 0.62 + 0.04 * np.sin(2 * math.pi * 3 * u)


def paint(uv):
    return np.where((uv[:, 1] > boundary(uv[:, 0]))[:, None], RED, GREEN)


def uv_sphere(name="UVSphere", segments=48, rings=24):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    kwargs = {"radius": 1.0} if bpy.app.version >= (3, 0, 0) else {"diameter": 1.0}
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, calc_uvs=True, **kwargs)
    bm.to_mesh(mesh)
    bm.free()
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers.active.data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    uv[:, 1] = 0.1 + 0.8 * uv[:, 1]
    mesh.uv_layers.active.data.foreach_set("uv", uv.ravel())
    return link(bpy.data.objects.new(name, mesh))


def painted_image():
    image = bpy.data.images.new("paint", SIZE, SIZE)
    centres = (np.arange(SIZE) + 0.5) / SIZE
    u, v = np.meshgrid(centres, centres)  # row i at v = (i + 0.5) / SIZE, as Blender stores rows bottom-up
    rgb = paint(np.stack([u.ravel(), v.ravel()], axis=1)).reshape(SIZE, SIZE, 3)
    pixels = np.concatenate([rgb, np.ones((SIZE, SIZE, 1))], axis=2).astype(np.float32)
    image.pixels.foreach_set(pixels.ravel())
    return image


def nearest_distances(a, b):
    """For each point of a, the distance to the nearest point of b."""
    return np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)).min(axis=1)


def curve_points(result):
    return np.concatenate([np.asarray(curve["points"], dtype=np.float64).reshape(-1, 3) for curve in result["curves"]])


def test_image_texture_gives_the_curves_of_equivalent_corner_colours(addon, scene):
    refine = addon.native.require("refine")
    start = time.perf_counter()
    obj = uv_sphere()
    image = painted_image()
    arrays = addon.mesh_input.read_mesh(obj)
    from_image = addon.colour_input.read_colours(obj, arrays, 'IMAGE', image=image)["corner_colours"]
    uv = np.empty(len(obj.data.loops) * 2, np.float32)
    obj.data.uv_layers.active.data.foreach_get("uv", uv)
    corner_uv = uv.reshape(-1, 2).astype(np.float64)[arrays.triangle_loops]  # (m, 3, 2)
    analytic = paint(corner_uv.reshape(-1, 2)).reshape(-1, 3, 3)
    differing = np.abs(from_image - analytic).max(axis=2) > 1e-6
    assert 0 < differing.mean() < 0.05  # only corners within a texel of the boundary blend

    V, F = arrays.V, arrays.F
    centres = V[F].mean(axis=1)
    cap = np.where(centres[:, 2] > 0.85, 0, -1).astype(np.int32)  # the same initial region for both runs
    options = dict(criterion="colour", balloon=5.0, max_steps=3000)
    first = refine(V, F, cap, corner_colours=np.ascontiguousarray(from_image), **options)
    second = refine(V, F, cap, corner_colours=np.ascontiguousarray(analytic), **options)

    edge = float(np.mean(np.linalg.norm(V[F] - V[np.roll(F, 1, axis=1)], axis=2)))
    a, b = curve_points(first), curve_points(second)
    assert len(a) > 10 and len(b) > 10
    mean_distance = 0.5 * (nearest_distances(a, b).mean() + nearest_distances(b, a).mean())
    print("texture vs corners: %.2f%% corners differ, mean curve distance %.4f (edge %.4f)"
          % (100 * differing.mean(), mean_distance, edge))
    assert mean_distance < 0.1 * edge, (mean_distance, edge)

    # Both found the painted boundary: the grown cap is the red part, except for triangles within a ring of it.
    triangle_uv = corner_uv.mean(axis=1)  # the UV sphere's triangles never straddle its seam in UV space
    red = triangle_uv[:, 1] > boundary(triangle_uv[:, 0])
    ring = 0.8 / 24
    clear = np.abs(triangle_uv[:, 1] - boundary(triangle_uv[:, 0])) > ring
    for result in (first, second):
        assert result["report"]["curve_count"] == 1
        assert ((np.asarray(result["face_labels"]) == 0) == red)[clear].all()

    # The same face labels except near the boundary (triangles within an edge and a half of either curve).
    first_labels = np.asarray(first["face_labels"])
    second_labels = np.asarray(second["face_labels"])
    near = np.minimum(nearest_distances(centres, a), nearest_distances(centres, b)) < 1.5 * edge
    assert (first_labels[~near] == second_labels[~near]).all()
    assert (first_labels != second_labels).mean() < 0.02
    assert time.perf_counter() - start < 10.0
