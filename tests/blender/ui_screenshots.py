# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's pictures in docs/addon.md, taken in Blender's real interface (under Xvfb):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup -noaudio --enable-event-simulate \
        --python tests/blender/ui_screenshots.py -- --out docs/img

A peanut-shaped mesh in two materials split along a wavy line off its waist, with a small third patch (it
vanishes), refined from the panel's button with the Materials source:
- panel.png: the sidebar before the run, the Flow sub-panel open;
- results.png: the sidebar after it, with the Results box;
- finished_run.png: the viewport after it, the refined curve (blue) at the waist's crease across the material
  boundary it started from.
Env SEGREFINE_ADDON_PATH: the staged add-on (build/addon).
"""
import math
import os
import sys

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ui_runner import fail, run, save_screenshot, segrefine, show_segrefine_tab, view3d  # noqa: E402

arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = arguments[arguments.index("--out") + 1] if "--out" in arguments else os.path.join("docs", "img")


def peanut():
    """Two lobes joined at a waist (a concave crease at x = 0), in materials Skin (0), Shirt (1) and Patch (2)."""
    mesh = bpy.data.meshes.new("Peanut")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=5, radius=1.0)
    for vertex in bm.verts:
        x, y, z = vertex.co
        waist = 1.0 - 0.4 * math.exp(-(x / 0.35) ** 2)
        vertex.co = (1.7 * x, waist * y, waist * z)
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new("Peanut", mesh)
    bpy.context.scene.collection.objects.link(obj)
    for name, colour in (("Skin", (0.8, 0.62, 0.45)), ("Shirt", (0.35, 0.6, 0.35)), ("Patch", (0.75, 0.3, 0.25))):
        material = bpy.data.materials.new(name)
        material.diffuse_color = (*colour, 1.0)
        mesh.materials.append(material)
    centres = np.empty(len(mesh.polygons) * 3, np.float32)
    mesh.polygons.foreach_get("center", centres)
    centres = centres.reshape(-1, 3)
    angle = np.arctan2(centres[:, 2], centres[:, 1])
    labels = (centres[:, 0] > 0.35 + 0.2 * np.sin(3 * angle)).astype(np.int32)
    labels[np.linalg.norm(centres - [-1.2, 0.0, 0.75], axis=1) < 0.12] = 2
    mesh.polygons.foreach_set("material_index", labels)
    mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh.polygons), bool))
    return obj


def click(window, x, y, away):
    """A left click at (x, y), then the pointer moved by `away` so that no tooltip covers the picture."""
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    yield 0.2
    window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x + away[0], y=y + away[1])


def steps():
    window, area, region = view3d()
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    obj = peanut()
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    bpy.context.scene.segrefine.segmentation_source = 'MATERIAL'
    space = area.spaces.active
    space.shading.type = 'SOLID'
    space.shading.color_type = 'MATERIAL'
    space.overlay.show_floor = space.overlay.show_axis_x = space.overlay.show_axis_y = False
    window.event_simulate(type='ESC', value='PRESS')  # closes the splash screen
    window.event_simulate(type='ESC', value='RELEASE')
    yield from show_segrefine_tab(window, area)
    view = space.region_3d
    view.view_rotation = (math.cos(0.6), math.sin(0.6), 0.0, 0.0)  # from the front, a little from above
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()
    yield 0.5
    sidebar = next(r for r in area.regions if r.type == 'UI')
    # Open the Flow sub-panel: a click on its header (the third one, about 313 px below the sidebar's top).
    yield from click(window, sidebar.x + 60, sidebar.y + sidebar.height - 313, (-400, 0))
    for _ in range(3):  # the opening animation: the headers below move down over a few redraws
        sidebar.tag_redraw()
        yield 0.5
    yield from save_screenshot(window, area, os.path.join(OUT, "panel.png"), sidebar)

    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.segrefine.refine('INVOKE_DEFAULT', True)
    for _ in range(600):
        yield 0.2
        if not segrefine.refine_modal.modal_state["running"]:
            break
    summary = segrefine.outputs.last_results(obj)
    if summary is None or summary["vanished"] != ["Patch"]:
        fail("the run did not end as the pictures show it: %s" % summary)
    obj.select_set(False)  # the selection outline would hide the curve's colour
    for r in area.regions:
        r.tag_redraw()
    yield 0.5
    yield from save_screenshot(window, area, os.path.join(OUT, "results.png"), sidebar)
    # The redo panel ("Adjust Last Operation") opened by a click on its header, bottom left.
    hud = next(r for r in area.regions if r.type == 'HUD')
    yield from click(window, hud.x + 40, hud.y + hud.height - 12, (400, 300))
    yield 0.5
    yield from save_screenshot(window, area, os.path.join(OUT, "finished_run.png"), area)


run(steps)
