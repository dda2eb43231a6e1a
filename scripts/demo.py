# SPDX-License-Identifier: GPL-3.0-or-later
"""The main job on a built-in default, inside background Blender:

    blender -b --factory-startup -noaudio --python-exit-code 1 --python scripts/demo.py -- \
        [--addon build/addon] [--out out] [--update-docs] [--clusters 5] [--max-steps 600] [--scheme SEMI_IMPLICIT|EXPLICIT]

1. generates a figure (body, head, two arms, two legs: overlapping ellipsoids joined into one object and merged by
   the voxel remesher into one closed manifold mesh with concave creases where the parts meet);
2. auto-segments it with CGAL's SDF segmentation (`bpy.ops.segrefine.auto_segment`);
3. refines that segmentation on the refine operator's path (`jobs.run_synchronously`: progress lines);
4. saves OUT/segrefine_demo.blend and OUT/segrefine_demo_report.json;
5. renders a before/after picture (Workbench): left the SDF segmentation with its boundaries (along mesh edges) in
   red, right the refined segmentation with the refined curves in blue. OUT/demo_before_after.png, or
   docs/img/demo_before_after.png with --update-docs;
6. cuts the figure along the refined curves (`bpy.ops.segrefine.cut`, one object per segment, kept hidden in the
   .blend) and renders the parts pulled apart: OUT/demo_parts.png (docs/img/ with --update-docs);
7. prints the report.

The rendering helpers here are reused by scripts/render_criteria.py.
"""
import argparse
import importlib
import json
import math
import os
import sys
import time

import bpy
import numpy as np
from mathutils import Vector

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RED = (0.9, 0.02, 0.02)
BLUE = (0.02, 0.15, 1.0)
# Pale segment colours (linear), far from the curves' red and blue.
PASTELS = [(0.85, 0.78, 0.55), (0.55, 0.80, 0.55), (0.80, 0.62, 0.80), (0.55, 0.78, 0.80), (0.88, 0.70, 0.55),
           (0.72, 0.72, 0.72), (0.80, 0.80, 0.45), (0.60, 0.85, 0.70), (0.75, 0.65, 0.55), (0.65, 0.70, 0.90)]


def load_addon(addon_dir):
    """Import and register the staged add-on package `addon_dir/segrefine` (no installation needed)."""
    addon_dir = os.path.abspath(addon_dir)
    if not os.path.isdir(os.path.join(addon_dir, "segrefine")):
        raise SystemExit("demo: no add-on package at %s/segrefine (run scripts/build.sh)" % addon_dir)
    sys.path.insert(0, addon_dir)
    package = importlib.import_module("segrefine")
    package.register()
    return package


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for collection in (bpy.data.meshes, bpy.data.curves, bpy.data.materials, bpy.data.cameras, bpy.data.lights):
        for block in list(collection):
            if block.users == 0:
                collection.remove(block)


def ellipsoid(name, centre, radii, rotation=(0.0, 0.0, 0.0)):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0, location=centre,
                                         rotation=rotation)
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = radii
    return obj


def make_figure(voxel_size=0.045):
    """A closed manifold figure: union of ellipsoids by the voxel remesher."""
    parts = [
        ellipsoid("body", (0, 0, 0), (0.62, 0.42, 0.95)),
        ellipsoid("head", (0, 0, 1.30), (0.40, 0.38, 0.42)),
        ellipsoid("arm_l", (0.95, 0, 0.35), (0.62, 0.17, 0.17), (0, math.radians(-25), 0)),
        ellipsoid("arm_r", (-0.95, 0, 0.35), (0.62, 0.17, 0.17), (0, math.radians(25), 0)),
        ellipsoid("leg_l", (0.30, 0, -1.25), (0.21, 0.21, 0.68), (0, math.radians(-8), 0)),
        ellipsoid("leg_r", (-0.30, 0, -1.25), (0.21, 0.21, 0.68), (0, math.radians(8), 0)),
    ]
    bpy.ops.object.select_all(action='DESELECT')
    for part in parts:
        part.select_set(True)
    bpy.context.view_layer.objects.active = parts[0]
    bpy.ops.object.join()
    figure = bpy.context.active_object
    figure.name = "Figure"
    figure.data.name = "Figure"
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    remesh = figure.modifiers.new("remesh", 'REMESH')
    remesh.mode = 'VOXEL'
    remesh.voxel_size = voxel_size
    remesh.adaptivity = 0.0
    bpy.ops.object.modifier_apply(modifier=remesh.name)
    smooth = figure.modifiers.new("smooth", 'SMOOTH')  # takes the voxel ripples out, keeps the creases
    smooth.factor = 0.5
    smooth.iterations = 3
    bpy.ops.object.modifier_apply(modifier=smooth.name)
    bpy.ops.object.shade_smooth()
    return figure


# Curves and colours for pictures ------------------------------------------------------------------------------------

def polygon_boundary_curves(mesh, polygon_labels):
    """Polylines (object space) along the mesh edges between polygons of different labels, chained at vertices of
    degree two and broken at junctions: the initial segmentation's boundaries as the user sees them."""
    loop_edges = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("edge_index", loop_edges)
    totals = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", totals)
    loop_polygons = np.repeat(np.arange(len(mesh.polygons)), totals)
    labels = np.asarray(polygon_labels)[loop_polygons]
    lowest = np.full(len(mesh.edges), np.iinfo(np.int64).max)
    highest = np.full(len(mesh.edges), np.iinfo(np.int64).min)
    np.minimum.at(lowest, loop_edges, labels)
    np.maximum.at(highest, loop_edges, labels)
    edge_vertices = np.empty(2 * len(mesh.edges), dtype=np.int32)
    mesh.edges.foreach_get("vertices", edge_vertices)
    edge_vertices = edge_vertices.reshape(-1, 2)[lowest != highest]
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    neighbours = {}
    for index, (a, b) in enumerate(edge_vertices):
        neighbours.setdefault(int(a), []).append(index)
        neighbours.setdefault(int(b), []).append(index)
    used = np.zeros(len(edge_vertices), dtype=bool)

    def walk(start, first_edge):
        chain = [start]
        vertex, edge = start, first_edge
        while True:
            used[edge] = True
            a, b = edge_vertices[edge]
            vertex = int(b) if int(a) == vertex else int(a)
            chain.append(vertex)
            if vertex == start or len(neighbours[vertex]) != 2:
                return chain
            edge = next((e for e in neighbours[vertex] if not used[e]), None)
            if edge is None:
                return chain

    curves = []
    starts = [v for v, edges in neighbours.items() if len(edges) != 2] + list(neighbours)
    for start in starts:
        for edge in neighbours[start]:
            if not used[edge]:
                chain = walk(start, edge)
                closed = chain[0] == chain[-1] and len(chain) > 3
                curves.append({"points": co[chain[:-1] if closed else chain], "closed": closed})
    return curves


def curve_object(name, curves, colour, bevel, parent=None):
    """A bevelled POLY curve object built as the add-on builds its outputs (load_addon first)."""
    outputs = importlib.import_module("segrefine.outputs")
    curve = outputs.build_curve_data(name, [item for item in curves if len(item["points"]) >= 2], bevel)
    material = bpy.data.materials.new(name)
    material.diffuse_color = (*colour, 1.0)
    curve.materials.append(material)
    obj = bpy.data.objects.new(name, curve)
    bpy.context.scene.collection.objects.link(obj)
    if parent is not None:
        obj.parent = parent
        obj.matrix_parent_inverse.identity()
    return obj


def paint_labels(obj, polygon_labels, palette=PASTELS):
    """Material slots coloured per label (Workbench's material colour): the segments as pale patches."""
    mesh = obj.data
    labels = np.asarray(polygon_labels)
    values = np.unique(labels)
    mesh.materials.clear()
    for index, value in enumerate(values):
        colour = (0.3, 0.3, 0.3) if value < 0 else palette[index % len(palette)]
        material = bpy.data.materials.get("label_%d" % index) or bpy.data.materials.new("label_%d" % index)
        material.diffuse_color = (*colour, 1.0)
        mesh.materials.append(material)
    mesh.polygons.foreach_set("material_index", np.searchsorted(values, labels).astype(np.int32))
    mesh.update()


def face_attribute(obj, name):
    attribute = obj.data.attributes[name]
    values = np.empty(len(obj.data.polygons), dtype=np.int32)
    attribute.data.foreach_get("value", values)
    return values


def setup_render(resolution=(900, 1000), colour_type='MATERIAL'):
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = 'PNG'
    scene.render.image_settings.color_mode = 'RGB'
    shading = scene.display.shading
    shading.light = 'STUDIO'
    shading.color_type = colour_type
    shading.show_cavity = False
    shading.show_shadows = False
    shading.show_specular_highlight = True
    scene.display.render_aa = '8'
    scene.view_settings.view_transform = 'Standard'
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.color = (1.0, 1.0, 1.0)


def aim_camera(target, direction, distance, lens=50.0, name="Camera"):
    """A camera at target + distance * direction looking at target (Z up)."""
    data = bpy.data.cameras.get(name) or bpy.data.cameras.new(name)
    data.lens = lens
    camera = bpy.data.objects.get(name)
    if camera is None:
        camera = bpy.data.objects.new(name, data)
        bpy.context.scene.collection.objects.link(camera)
    direction = Vector(direction).normalized()
    camera.location = Vector(target) + distance * direction
    camera.rotation_euler = (-direction).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.scene.camera = camera
    return camera


def caption(text, colour, camera, offset=(0.0, -0.9), size=0.055):
    """A text object fixed in front of the camera (camera-local coordinates, 2 units ahead)."""
    data = bpy.data.curves.new("caption", 'FONT')
    data.body = text
    data.size = size
    data.align_x = 'CENTER'
    material = bpy.data.materials.new("caption")
    material.diffuse_color = (*colour, 1.0)
    data.materials.append(material)
    obj = bpy.data.objects.new("caption", data)
    bpy.context.scene.collection.objects.link(obj)
    obj.parent = camera
    lens = camera.data.lens
    half_width = 2.0 * 18.0 / lens  # sensor 36 mm (fit: the wider side)
    aspect = bpy.context.scene.render.resolution_y / bpy.context.scene.render.resolution_x
    obj.location = (offset[0] * half_width, offset[1] * half_width * min(1.0, aspect), -2.0)
    return obj


def render_to(path):
    scene = bpy.context.scene
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return path


def side_by_side(paths, out_path, gap=8):
    """Concatenate PNGs of the same height left to right (white gaps) into out_path."""
    images = [bpy.data.images.load(path) for path in paths]
    height = images[0].size[1]
    arrays = []
    for image in images:
        width, h = image.size
        if h != height:
            raise ValueError("side_by_side: images of different heights")
        pixels = np.empty(width * h * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        arrays.append(pixels.reshape(h, width, 4))
        arrays.append(np.ones((h, gap, 4), dtype=np.float32))
    combined = np.concatenate(arrays[:-1], axis=1)
    result = bpy.data.images.new("side_by_side", combined.shape[1], height, alpha=False)
    result.pixels.foreach_set(combined.ravel())
    result.filepath_raw = out_path
    result.file_format = 'PNG'
    result.save()
    for image in images + [result]:
        bpy.data.images.remove(image)
    return out_path


def explode(parts, centre_object, factor):
    """Move each part away from centre_object's centroid by factor times its own centroid's offset."""
    def centroid(obj):
        points = np.empty(3 * len(obj.data.vertices))
        obj.data.vertices.foreach_get("co", points)
        local = points.reshape(-1, 3).mean(axis=0)
        return np.array(obj.matrix_world @ Vector(local))
    centre = centroid(centre_object)
    for obj in parts:
        obj.location = Vector(np.array(obj.location) + factor * (centroid(obj) - centre))
    bpy.context.view_layer.update()


def set_visible(objects, visible):
    for obj in objects:
        obj.hide_render = not visible
        obj.hide_viewport = not visible


def mean_edge_length(obj):
    mesh = obj.data
    edges = np.empty(2 * len(mesh.edges), dtype=np.int32)
    mesh.edges.foreach_get("vertices", edges)
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    edges = edges.reshape(-1, 2)
    return float(np.linalg.norm(co[edges[:, 0]] - co[edges[:, 1]], axis=1).mean())


# The demo -----------------------------------------------------------------------------------------------------------

def parse_arguments(argv):
    parser = argparse.ArgumentParser(prog="blender -b --python scripts/demo.py --")
    parser.add_argument("--addon", default=os.path.join(REPO, "build", "addon"),
                        help="directory holding the staged add-on package segrefine/ (default build/addon)")
    parser.add_argument("--out", default=os.path.join(REPO, "out"), help="output directory (default out/)")
    parser.add_argument("--update-docs", action="store_true",
                        help="write the picture to docs/img/demo_before_after.png instead of the out directory")
    parser.add_argument("--clusters", type=int, default=5, help="SDF clusters for the auto-segmentation")
    parser.add_argument("--max-steps", type=int, default=600,
                        help="step cap (default 600: the energy is flat from about step 470 on this figure)")
    parser.add_argument("--scheme", default="SEMI_IMPLICIT", choices=("SEMI_IMPLICIT", "EXPLICIT"),
                        help="time stepping of the flow (default semi-implicit: converges in far fewer steps)")
    return parser.parse_args(argv)


def segment_figure(package, figure, clusters):
    """The SDF segmentation of `figure` by bpy.ops.segrefine.auto_segment; returns its per-polygon labels."""
    bpy.context.scene.segrefine.auto_segments = clusters
    bpy.ops.object.select_all(action='DESELECT')
    figure.select_set(True)
    bpy.context.view_layer.objects.active = figure
    if bpy.ops.segrefine.auto_segment() != {'FINISHED'}:
        raise SystemExit("demo: auto-segment failed")
    initial = face_attribute(figure, package.auto_segmentation.INITIAL_ATTRIBUTE)
    print("demo: SDF segmentation: %d segments" % len(np.unique(initial)), flush=True)
    return initial


def refine_figure(package, max_steps, scheme):
    """The refine operator's path (jobs.run_synchronously, what bpy.ops.segrefine.refine runs in background mode:
    prints progress lines, writes the outputs): (its jobs, with the core's reports; its seconds)."""
    settings = bpy.context.scene.segrefine
    settings.criterion, settings.max_steps, settings.scheme = 'CONCAVITY', max_steps, scheme
    settings.curve_thickness = 0.45
    started = time.perf_counter()
    objects = package.jobs.required_objects(bpy.context, "")
    jobs = package.jobs.run_synchronously(bpy.context, objects, package.properties.settings_dict(settings))
    return jobs, time.perf_counter() - started


def render_before_after(figure, labels, curve_objects, out, picture_dir):
    """picture_dir/demo_before_after.png: left the SDF segmentation with its boundaries, right the refined one with
    its curves (`labels`, `curve_objects`: initial and refined). Returns its path and the two captions."""
    setup_render()
    camera = aim_camera((0, 0, -0.1), (0.55, -1.0, 0.28), 6.6)
    captions = (caption("SDF segmentation (red: its boundaries)", (0.5, 0.0, 0.0), camera),
                caption("refined (blue: the curves)", (0.0, 0.05, 0.5), camera))
    paths = []
    for side, name in enumerate(("demo_before.png", "demo_after.png")):
        paint_labels(figure, labels[side])
        set_visible([curve_objects[side], captions[side]], True)
        set_visible([curve_objects[1 - side], captions[1 - side]], False)
        paths.append(render_to(os.path.join(out, name)))
    return side_by_side(paths, os.path.join(picture_dir, "demo_before_after.png")), captions


def render_parts(figure, refined_curves, refined_caption, picture_dir):
    """The figure cut along its refined curves (segrefine.cut: one object per segment), pulled apart:
    picture_dir/demo_parts.png. The parts stay in the scene, hidden. Returns the picture's path and the parts."""
    existing = set(bpy.data.objects)
    if bpy.ops.segrefine.cut(mode='OBJECTS') != {'FINISHED'}:
        raise SystemExit("demo: cut failed")
    parts = [obj for obj in bpy.data.objects if obj not in existing and obj.type == 'MESH']
    explode(parts, figure, factor=0.3)
    camera = aim_camera((0, 0, -0.15), (0.55, -1.0, 0.28), 8.4)
    caption_parts = caption("cut along the curves: %d parts" % len(parts), (0.0, 0.05, 0.5), camera,
                            offset=(0.0, -0.95))
    set_visible([figure, refined_curves, refined_caption], False)
    exploded = render_to(os.path.join(picture_dir, "demo_parts.png"))
    set_visible([figure, refined_curves], True)
    for obj in parts:  # kept in the .blend, hidden: the exploded parts sit around the figure
        obj.hide_set(True)
    bpy.data.objects.remove(caption_parts)
    return exploded, parts


def print_report(report):
    print("demo: report")
    for key, value in report.items():
        if isinstance(value, dict):
            print("  %s:" % key)
            for name, item in value.items():
                print("    %-24s %s" % (name, ("%.4g" % item) if isinstance(item, float) else item))
        else:
            print("  %-26s %s" % (key, ("%.4g" % value) if isinstance(value, float) else value))


def main(argv):
    arguments = parse_arguments(argv)
    started = time.perf_counter()
    os.makedirs(arguments.out, exist_ok=True)
    package = load_addon(arguments.addon)
    clear_scene()

    figure = make_figure()
    print("demo: figure with %d vertices, %d faces" % (len(figure.data.vertices), len(figure.data.polygons)),
          flush=True)
    initial = segment_figure(package, figure, arguments.clusters)
    jobs, refine_seconds = refine_figure(package, arguments.max_steps, arguments.scheme)
    refined = face_attribute(figure, package.outputs.LABEL_ATTRIBUTE)
    refined_curves = bpy.data.objects[package.outputs.output_name(figure)]
    refined_curves.data.materials[0].diffuse_color = (*BLUE, 1.0)
    edge = mean_edge_length(figure)
    initial_curves = curve_object("Figure_initial", polygon_boundary_curves(figure.data, initial), RED,
                                  0.45 * edge, parent=figure)

    # The report: what the run returned (the core's report), plus the demo's own numbers.
    report = {
        "mesh": {"vertices": len(figure.data.vertices), "faces": len(figure.data.polygons), "mean_edge_length": edge},
        "initial_segments": int(len(np.unique(initial))),
        "refined_segments": int(len(np.unique(refined))),
        "initial_boundary_length": curve_length(initial_curves),
        "refined_boundary_length": curve_length(refined_curves),
        "refined_curves": len(refined_curves.data.splines),
        "faces_changed_label": int((initial != refined).sum()),
        "refine_seconds": refine_seconds,
        "core": core_summary(jobs[0].result.report) if jobs else {},
    }

    picture_dir = os.path.join(REPO, "docs", "img") if arguments.update_docs else arguments.out
    os.makedirs(picture_dir, exist_ok=True)
    picture, captions = render_before_after(figure, (initial, refined), (initial_curves, refined_curves),
                                            arguments.out, picture_dir)
    exploded, parts = render_parts(figure, refined_curves, captions[1], picture_dir)
    report["parts"] = len(parts)
    # The .blend: the refined segments as materials, both curve sets shown (initial red, refined blue).
    for obj in captions:
        bpy.data.objects.remove(obj)
    set_visible([initial_curves, refined_curves], True)
    viewport_material_colours()
    blend_path = os.path.join(arguments.out, "segrefine_demo.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend_path)

    report["seconds"] = time.perf_counter() - started
    with open(os.path.join(arguments.out, "segrefine_demo_report.json"), "w") as stream:
        json.dump(report, stream, indent=2, default=str)
    print("demo: saved %s" % blend_path)
    print("demo: picture %s (left: initial SDF boundaries in red; right: refined curves in blue)" % picture)
    print("demo: parts %s (the figure cut along the refined curves)" % exploded)
    print_report(report)
    return 0


def core_summary(report):
    """The core's report without its long per-event and per-curve lists (counted instead)."""
    summary = {}
    for key, value in report.items():
        if isinstance(value, (list, tuple)) and len(value) > 4:
            summary[key] = "%d entries" % len(value)
        elif hasattr(value, "tolist"):
            summary[key] = value.tolist() if getattr(value, "size", 0) <= 4 else "array %s" % (value.shape,)
        else:
            summary[key] = value
    return summary


def curve_length(obj):
    total = 0.0
    for spline in obj.data.splines:
        co = np.empty(4 * len(spline.points))
        spline.points.foreach_get("co", co)
        co = co.reshape(-1, 4)[:, :3]
        if spline.use_cyclic_u:
            co = np.vstack([co, co[:1]])
        total += float(np.linalg.norm(np.diff(co, axis=0), axis=1).sum())
    return total


def viewport_material_colours():
    """Solid viewports of the saved .blend show material colours (the segments and the curves)."""
    for area_screen in bpy.data.screens:
        for area in area_screen.areas:
            if area.type == 'VIEW_3D':
                for space in area.spaces:
                    if space.type == 'VIEW_3D':
                        space.shading.color_type = 'MATERIAL'


if __name__ == "__main__":
    sys.exit(main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []))
