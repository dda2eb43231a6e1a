# SPDX-License-Identifier: GPL-3.0-or-later
"""The default refinement finds a concave crease from either side on meshes as Blender makes them: a body (unit
sphere) joined with a limb at an oblique angle, with a thin handle, or with two fingers side by side, merged by the
voxel remesher. The crease is known exactly (where the analytic surfaces meet); the remesher rounds it by about half
an edge, so the reference is the analytic crease moved onto the mesh (its nearest surface points). The initial
boundary is the crease moved 2, 4 or 6 edge lengths onto the body or onto the attached part."""
import math

import bmesh
import bpy
import numpy as np
import pytest
from mathutils import Vector
from mathutils.bvhtree import BVHTree

VOXEL = 0.03  # about 25K vertices per mesh


def cylinder_frame(axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    u = np.cross(axis, [0.0, 1.0, 0.0] if abs(axis[1]) < 0.9 else [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    return axis, u, np.cross(axis, u)


class Cylinder:
    """A cylinder of radius r about the line foot + t axis (axis in the xz plane), t >= 0 outside the body."""

    def __init__(self, foot, axis, r):
        self.foot, self.r = np.asarray(foot, float), r
        self.axis, self.u, self.v = cylinder_frame(axis)

    def add(self, length=3.0):
        centre = self.foot + 0.5 * length * self.axis
        bpy.ops.mesh.primitive_cylinder_add(vertices=96, radius=self.r, depth=length, location=centre,
                                            rotation=(0.0, math.atan2(self.axis[0], self.axis[2]), 0.0))
        return bpy.context.object

    def surface_grid(self, n=4000, m=4000, length=3.0):
        """Points on the surface in lines running outward along the axis."""
        theta = np.linspace(0, 2 * np.pi, n, endpoint=False)[:, None, None]
        t = np.linspace(0, length, m)[None, :, None]
        return self.foot + t * self.axis + self.r * (np.cos(theta) * self.u + np.sin(theta) * self.v)

    def distance(self, P):
        q = P - self.foot
        t = q @ self.axis
        radial = np.linalg.norm(q - t[:, None] * self.axis, axis=1)
        return np.abs(radial - self.r) + np.maximum(0.0, -t)


class Torus:
    """A torus about the y axis through centre, major radius R, tube radius r."""

    def __init__(self, centre, R, r):
        self.centre, self.R, self.r = np.asarray(centre, float), R, r

    def add(self):
        bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=32, major_radius=self.R,
                                         minor_radius=self.r, location=self.centre, rotation=(math.pi / 2, 0, 0))
        return bpy.context.object

    def surface_grid(self, n=6000, m=600):
        """Points on the surface in lines running around the major circle."""
        around = np.linspace(0, 2 * np.pi, n, endpoint=False)[None, :]
        tube = np.linspace(0, 2 * np.pi, m, endpoint=False)[:, None]
        ring = self.R + self.r * np.cos(tube)
        y = np.broadcast_to(self.r * np.sin(tube), (len(tube), around.shape[1]))
        return self.centre + np.stack([ring * np.cos(around), y, ring * np.sin(around)], axis=-1)

    def distance(self, P):
        q = P - self.centre
        return np.abs(np.hypot(np.hypot(q[:, 0], q[:, 2]) - self.R, q[:, 1]) - self.r)


CASES = {
    # Leaning 50 degrees and off the body's centre: the limb meets the body at an acute angle on one side.
    "oblique_limb": [Cylinder((-0.35, 0.0, 0.0), (math.sin(math.radians(50)), 0.0, math.cos(math.radians(50))), 0.3)],
    "thin_handle": [Torus((0.9, 0.0, 0.0), 0.7, 0.12)],
    # 0.14 apart at their feet: each boundary's tube reaches the other finger's crease.
    "two_fingers": [Cylinder((0.0, y, 0.0), (0.0, 0.0, 1.0), 0.18) for y in (-0.25, 0.25)],
}


def body_crossings(grid):
    """Where lines of surface points cross the unit sphere (the body): the crease, sampled densely."""
    s = np.linalg.norm(grid, axis=-1) - 1.0
    i, j = np.nonzero((s[:, :-1] < 0) != (s[:, 1:] < 0))
    w = s[i, j] / (s[i, j] - s[i, j + 1])
    return grid[i, j] + w[:, None] * (grid[i, j + 1] - grid[i, j])


def voxel_mesh(parts):
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0)
    body = bpy.context.object
    added = [part.add() for part in parts]  # each add selects only the new object
    for obj in [body, *added]:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = body
    bpy.ops.object.join()
    remesh = body.modifiers.new("remesh", 'REMESH')
    remesh.mode, remesh.voxel_size, remesh.adaptivity = 'VOXEL', VOXEL, 0.0
    bpy.ops.object.modifier_apply(modifier=remesh.name)
    bm = bmesh.new()
    bm.from_mesh(body.data)
    bmesh.ops.remove_doubles(bm, verts=bm.verts[:], dist=1e-5)  # the remesher leaves coincident vertex pairs
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method='SHORT_EDGE')
    bm.verts.ensure_lookup_table()
    V = np.array([v.co[:] for v in bm.verts])
    F = np.array([[v.index for v in f.verts] for f in bm.faces], np.int32)
    bm.free()
    return V, F


def nearest(points, samples):
    """Distance from each point to the nearest sample, and that sample's index (blocks keep memory small)."""
    out_d, out_i = np.empty(len(points)), np.empty(len(points), int)
    for start in range(0, len(points), 256):
        d = np.linalg.norm(points[start:start + 256, None, :] - samples[None, :, :], axis=2)
        out_i[start:start + 256] = d.argmin(axis=1)
        out_d[start:start + 256] = d.min(axis=1)
    return out_d, out_i


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request, addon):
    parts = CASES[request.param]
    V, F = voxel_mesh(parts)
    crease = [body_crossings(part.surface_grid()) for part in parts]
    tree = BVHTree.FromPolygons([Vector(v) for v in V], F.tolist())
    on_mesh = [np.array([tree.find_nearest(Vector(p))[0][:] for p in c]) for c in crease]
    h = np.linalg.norm(V[F[:, [1, 2, 0]]] - V[F], axis=2).mean()
    centres = V[F].mean(axis=1)
    body = np.abs(np.linalg.norm(centres, axis=1) - 1.0)
    to_part = np.array([part.distance(centres) for part in parts])
    part = to_part.argmin(axis=0)
    # Signed distance to the crease: positive on the attached parts, negative on the body.
    d = np.min([nearest(centres, c)[0] for c in crease], axis=0)
    signed = np.where(to_part.min(axis=0) < body, d, -d)
    return request.param, V, F, h, part, signed, on_mesh


@pytest.mark.parametrize("side", [-1, 1])
@pytest.mark.parametrize("rings", [2, 4, 6])
def test_boundary_finds_the_crease_from_either_side(addon, case, side, rings):
    name, V, F, h, part, signed, on_mesh = case
    labels = np.where(signed > side * rings * h, part + 1, 0).astype(np.int32)
    out = addon.native.get().refine(V, F, labels)
    report = out["report"]
    assert report["converged"], report["reason"]
    assert len(out["curves"]) == len(on_mesh) * (2 if name == "thin_handle" else 1)
    for curve in out["curves"]:
        # Each curve lies at its own part's crease (the fingers' tubes overlap: neither takes the other's).
        reference = on_mesh[max(curve["segments"]) - 1]
        distance = nearest(curve["points"], reference)[0]
        assert distance.mean() < 0.5 * h, "%s: mean %.2f edges from the crease" % (name, distance.mean() / h)
        assert distance.max() < 1.5 * h, "%s: %.2f edges from the crease" % (name, distance.max() / h)
    assert report["energy_after"] < report["energy_before"]
