# SPDX-License-Identifier: GPL-3.0-or-later
"""Pictures of the criteria beyond concavity (the paper's Section 7), inside background Blender:

    blender -b --factory-startup -noaudio --python-exit-code 1 --python scripts/render_criteria.py -- \
        [--addon build/addon] [--out docs/img]

criteria_colour.png (Section 7.1, criterion 'colour', vertex colours, the hue measure), two panels:
  left   a sphere painted in two colours with a wavy boundary; the initial region is a small cap at the north pole,
         the rest of the sphere unlabelled; the balloon (nu = +5) grows the cap until the colour edge holds it;
  right  three grey blobs on a yellow sphere; one initial region (the sphere above latitude -6 degrees, all three
         blobs inside), the rest unlabelled; the balloon (nu = -5) shrinks it and the single curve splits into three, one
         around each blob (the paper's Fig. 7).
criteria_constriction.png (Section 7.2, criterion 'constriction', g = 1): a closed vase with two necks (radius 0.45
  at z = -0.6, 0.6 at z = 0.6); two initial curves (three bands of labels) off the necks; each settles at its own
  neck (semi-implicit scheme). The curve lengths are printed next to the necks' perimeters.
Initial curves (red) are the boundaries of the initial labels along mesh edges; final curves (blue) are the core's.

These call the compiled core `refine` directly (through the add-on package's lazy import): a single region with the
rest unlabelled (-1), which the balloon needs, is not a segmentation the add-on's operator accepts.
"""
import argparse
import math
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import demo  # noqa: E402  (scripts/demo.py: rendering helpers)

RED, BLUE = demo.RED, demo.BLUE


def new_mesh_object(name, V, F):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(V.tolist(), [], F.tolist())
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    for polygon in mesh.polygons:
        polygon.use_smooth = True
    return obj


def icosphere(name, subdivisions=5):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=subdivisions, radius=1.0)
    obj = bpy.context.active_object
    obj.name = name
    bpy.ops.object.shade_smooth()
    return obj


def arrays(obj):
    mesh = obj.data
    mesh.calc_loop_triangles()
    V = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", V)
    F = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", F)
    return V.reshape(-1, 3), F.reshape(-1, 3)


def set_point_colours(obj, colours_linear):
    """A POINT colour attribute (float, scene-linear), made active for Workbench's Attribute colour."""
    mesh = obj.data
    rgba = np.ones((len(mesh.vertices), 4), dtype=np.float32)
    rgba[:, :3] = colours_linear
    attribute = mesh.color_attributes.new("Col", 'FLOAT_COLOR', 'POINT')
    attribute.data.foreach_set("color", rgba.ravel())
    mesh.color_attributes.active_color = attribute
    mesh.attributes.active_color = attribute


def tube_mesh_object(name, curves, colour, radius):
    """The curves as a bevelled-curve mesh with a uniform colour attribute (Workbench shows attribute colours)."""
    obj = demo.curve_object(name, curves, colour, radius)
    bpy.ops.object.select_all(action='DESELECT')
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.convert(target='MESH')
    obj = bpy.context.active_object
    set_point_colours(obj, np.tile(np.asarray(colour, dtype=np.float32), (len(obj.data.vertices), 1)))
    return obj


def triangle_boundary_curves(obj, triangle_labels):
    """Initial boundaries (along mesh edges) of per-triangle labels; the meshes here are all triangles."""
    return demo.polygon_boundary_curves(obj.data, np.asarray(triangle_labels))


def curve_length(points, closed):
    points = np.asarray(points)
    if closed:
        points = np.vstack([points, points[:1]])
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def srgb_to_linear(colour):
    colour = np.asarray(colour, dtype=np.float64)
    return np.where(colour <= 0.04045, colour / 12.92, ((colour + 0.055) / 1.055) ** 2.4)


def render_panel(path, objects):
    """Render only `objects` (every other object hidden) to path."""
    for obj in bpy.context.scene.objects:
        if obj.type != 'CAMERA':
            demo.set_visible([obj], obj in objects)
    demo.render_to(path)


# Colour -------------------------------------------------------------------------------------------------------------

def colour_case(refine, name, paint, initial_inside, balloon, offset, max_steps):
    """A sphere at `offset`, painted by `paint(V) -> sRGB (n, 3)`, refined with the colour criterion from the region
    `initial_inside(triangle centres) -> bool` (label 0; the rest -1). Returns the objects to render and a line."""
    sphere = icosphere(name)
    V, F = arrays(sphere)
    srgb = paint(V)
    set_point_colours(sphere, srgb_to_linear(srgb))
    centres = V[F].mean(axis=1)
    labels = np.where(initial_inside(centres / np.linalg.norm(centres, axis=1, keepdims=True)), 0, -1)
    labels = labels.astype(np.int32)
    started = time.perf_counter()
    result = refine(V, F, labels, criterion="colour", vertex_colours=srgb, balloon=balloon, max_steps=max_steps)
    seconds = time.perf_counter() - started
    edge = float(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).mean())
    before = triangle_boundary_curves(sphere, labels)
    after = [dict(points=np.asarray(c["points"]), closed=bool(c["closed"])) for c in result["curves"]]
    red = tube_mesh_object(name + "_initial", before, RED, 0.5 * edge)
    blue = tube_mesh_object(name + "_final", after, BLUE, 0.5 * edge)
    for obj in (sphere, red, blue):
        obj.location = offset
    report = result["report"]
    line = ("%s: balloon %+g, %d initial curve(s) -> %d final curve(s), %s steps, %s, %.1f s"
            % (name, balloon, len(before), len(after), report.get("steps"),
               "converged" if report.get("converged") else "not converged (%s)" % report.get("reason", ""),
               seconds))
    return [sphere, red, blue], line, after


def wave(longitude):
    return 0.15 * np.sin(3 * longitude)


def render_colour(refine, out_dir, work_dir):
    yellow, teal = np.array([0.95, 0.78, 0.20]), np.array([0.15, 0.62, 0.55])

    def two_colours(V):
        north = V[:, 2] > wave(np.arctan2(V[:, 1], V[:, 0]))
        return np.where(north[:, None], yellow, teal)

    objects_a, line_a, curves_a = colour_case(
        refine, "wavy", two_colours, lambda c: c[:, 2] > 0.85, balloon=5.0, offset=(0, 0, 0), max_steps=4000)
    # Distance of the final curve to the colour boundary, in latitude (radians ~ distance on the unit sphere).
    points = np.concatenate([c["points"] for c in curves_a])
    distance = np.abs(np.arcsin(np.clip(points[:, 2], -1, 1)) - np.arcsin(wave(np.arctan2(points[:, 1],
                                                                                           points[:, 0]))))
    line_a += ", mean distance to the colour edge %.4f" % distance.mean()

    # Three blobs at latitude 40 degrees, 120 degrees apart in longitude.
    longitudes = np.radians([0.0, 120.0, 240.0])
    latitude = np.radians(40.0)
    centres = np.stack([np.cos(latitude) * np.cos(longitudes), np.cos(latitude) * np.sin(longitudes),
                        np.full(3, np.sin(latitude))], axis=1)
    grey, sand = np.array([0.5, 0.5, 0.5]), np.array([0.92, 0.82, 0.35])

    def blobs(V):
        unit = V / np.linalg.norm(V, axis=1, keepdims=True)
        inside = (np.linalg.norm(unit[:, None, :] - centres[None], axis=2) < 0.35).any(axis=1)
        return np.where(inside[:, None], grey, sand)

    objects_b, line_b, _ = colour_case(
        refine, "blobs", blobs, lambda c: c[:, 2] > -0.1, balloon=-5.0, offset=(0, 0, 0), max_steps=3000)
    print("criteria: " + line_a, flush=True)
    print("criteria: " + line_b, flush=True)

    demo.setup_render(resolution=(800, 800), colour_type='VERTEX')
    camera_a = demo.aim_camera((0, 0, 0), (0.35, -1.0, 0.75), 5.2)
    caption_a = demo.caption("wavy edge: cap grown (balloon +5)", (0.1, 0.1, 0.1), camera_a, size=0.06)
    set_caption_colour(caption_a)
    left = os.path.join(work_dir, "colour_wavy.png")
    render_panel(left, objects_a + [caption_a])
    bpy.data.objects.remove(caption_a)
    # From 60 degrees up, between two blobs: all three blobs and the front of the initial curve are in view.
    elevation, azimuth = np.radians(58.0), np.radians(60.0)
    camera_b = demo.aim_camera((0, 0, 0), (np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth),
                                           np.sin(elevation)), 5.2)
    caption_b = demo.caption("3 blobs from 1 curve (balloon -5)", (0.1, 0.1, 0.1), camera_b, size=0.06)
    set_caption_colour(caption_b)
    right = os.path.join(work_dir, "colour_blobs.png")
    render_panel(right, objects_b + [caption_b])
    bpy.data.objects.remove(caption_b)
    return demo.side_by_side([left, right], os.path.join(out_dir, "criteria_colour.png")), [line_a, line_b]


def set_caption_colour(caption):
    """Captions are text (no colour attribute): as a mesh with a dark colour attribute for Workbench's Attribute."""
    bpy.ops.object.select_all(action='DESELECT')
    caption.select_set(True)
    bpy.context.view_layer.objects.active = caption
    bpy.ops.object.convert(target='MESH')
    set_point_colours(caption, np.tile(np.array([0.05, 0.05, 0.05], np.float32), (len(caption.data.vertices), 1)))


# Constriction -------------------------------------------------------------------------------------------------------

def neck_profile(z):
    """Radius of the vase at height z in [-1.5, 1.5]: necks of radius 0.45 at z = -0.6 and 0.6 at z = 0.6, rounded
    ends."""
    r = 1 - 0.55 * np.exp(-(z + 0.6) ** 2 / 0.08) - 0.4 * np.exp(-(z - 0.6) ** 2 / 0.08)
    return r * np.sqrt(np.clip(1 - (z / 1.5) ** 8, 0, 1))


def vase(around=72, rings=120):
    """A closed surface of revolution: `rings` rings of `around` vertices plus a pole at each end."""
    z = np.linspace(-1.5, 1.5, rings + 2)[1:-1]
    r = neck_profile(z)
    angles = 2 * np.pi * np.arange(around) / around
    ring_points = np.stack([np.outer(r, np.cos(angles)), np.outer(r, np.sin(angles)),
                            np.repeat(z[:, None], around, axis=1)], axis=2).reshape(-1, 3)
    V = np.vstack([ring_points, [[0, 0, -1.5]], [[0, 0, 1.5]]])
    bottom, top = len(ring_points), len(ring_points) + 1
    faces = []
    for i in range(rings - 1):
        for j in range(around):
            a, b = i * around + j, i * around + (j + 1) % around
            c, d = a + around, b + around
            faces += [(a, b, d), (a, d, c)]
    for j in range(around):
        faces.append((bottom, (j + 1) % around, j))
        last = (rings - 1) * around
        faces.append((top, last + j, last + (j + 1) % around))
    return V, np.asarray(faces, dtype=np.int32)


def render_constriction(refine, out_dir, work_dir):
    V, F = vase()
    obj = new_mesh_object("vase", V, F)
    centres = V[F].mean(axis=1)
    labels = np.where(centres[:, 2] < -0.25, 0, np.where(centres[:, 2] < 0.95, 1, 2)).astype(np.int32)
    started = time.perf_counter()
    result = refine(V, F, labels, criterion="constriction", scheme="semi_implicit", max_steps=4000)
    seconds = time.perf_counter() - started
    report = result["report"]
    lines = ["vase: %d vertices, %d triangles; %s steps, %s, %.1f s"
             % (len(V), len(F), report.get("steps"),
                "converged" if report.get("converged") else "not converged (%s)" % report.get("reason", ""),
                seconds)]
    necks = {-0.6: 0.45, 0.6: 0.6}
    for curve in result["curves"]:
        points = np.asarray(curve["points"])
        height = float(points[:, 2].mean())
        neck = min(necks, key=lambda zn: abs(zn - height))
        lines.append("curve at z = %+.3f: length %.4f (the neck at z = %+.1f: 2 pi r = %.4f, radius %.2f)"
                     % (height, curve_length(points, curve["closed"]), neck, 2 * math.pi * necks[neck],
                        necks[neck]))
    for line in lines:
        print("criteria: " + line, flush=True)
    edge = float(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).mean())
    set_point_colours(obj, np.tile(np.array([0.7, 0.7, 0.68], np.float32), (len(V), 1)))
    before = tube_mesh_object("vase_initial", triangle_boundary_curves(obj, labels), RED, 0.6 * edge)
    after = tube_mesh_object("vase_final", [dict(points=np.asarray(c["points"]), closed=bool(c["closed"]))
                                            for c in result["curves"]], BLUE, 0.6 * edge)
    demo.setup_render(resolution=(700, 900), colour_type='VERTEX')
    camera = demo.aim_camera((0, 0, 0), (0.0, -1.0, 0.35), 8.0)
    caption = demo.caption("constriction: red initial, blue final", (0.1, 0.1, 0.1), camera, size=0.06)
    set_caption_colour(caption)
    path = os.path.join(out_dir, "criteria_constriction.png")
    render_panel(path, [obj, before, after, caption])
    return path, lines


def main(argv):
    parser = argparse.ArgumentParser(prog="blender -b --python scripts/render_criteria.py --")
    parser.add_argument("--addon", default=os.path.join(demo.REPO, "build", "addon"))
    parser.add_argument("--out", default=os.path.join(demo.REPO, "docs", "img"),
                        help="where the two pictures go (default docs/img)")
    parser.add_argument("--work", default=os.path.join(demo.REPO, "out"), help="intermediate renders (default out/)")
    arguments = parser.parse_args(argv)
    os.makedirs(arguments.out, exist_ok=True)
    os.makedirs(arguments.work, exist_ok=True)
    package = demo.load_addon(arguments.addon)
    refine = package.native.require("refine")
    demo.clear_scene()
    colour_path, _ = render_colour(refine, arguments.out, arguments.work)
    demo.clear_scene()
    constriction_path, _ = render_constriction(refine, arguments.out, arguments.work)
    print("criteria: wrote %s and %s" % (colour_path, constriction_path), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []))
