# SPDX-License-Identifier: GPL-3.0-or-later
"""The modal run in Blender's real interface (under Xvfb):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup -noaudio --enable-event-simulate \
        --python tests/blender/ui_modal.py -- [--screenshot build/panel.png]

Checks, with the compiled core: progress advances, the live preview updates while the flow runs, Esc cancels and
leaves the scene exactly as before; no text of the panels is cut off at the sidebar's width (layout_check.py); a
finished run names its vanished segment in the results and can be undone with ed.undo; the redo panel offers the
artist's options and a redo with Keep Segments keeps every segment; Esc cancels Auto-segment leaving the scene and
the settings unchanged. Saves a screenshot of the sidebar panel. Exits 0 on success, 1 on a failed check (printing
which). Env SEGREFINE_ADDON_PATH: the staged add-on (build/addon).
"""
import os
import sys
import time

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import layout_check  # noqa: E402
from helpers import snapshot  # noqa: E402
from ui_runner import fail, log, run, save_screenshot, segrefine, show_segrefine_tab, view3d  # noqa: E402

arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
screenshot_path = arguments[arguments.index("--screenshot") + 1] if "--screenshot" in arguments else None
TIMEOUT = 120.0


def make_object(name, subdivisions):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, radius=1.0)
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    centres = np.empty(len(mesh.polygons) * 3, np.float32)
    mesh.polygons.foreach_get("center", centres)
    centres = centres.reshape(-1, 3)
    # Two segments split along a wavy line: something for the flow to straighten; a small disc that vanishes.
    labels = (centres[:, 2] > 0.3 * np.sin(5 * np.arctan2(centres[:, 1], centres[:, 0]))).astype(np.int32)
    labels[np.linalg.norm(centres - [1, 0, 0], axis=1) < 0.3] = 2
    attribute = mesh.attributes.new("parts", 'INT', 'FACE')
    attribute.data.foreach_set("value", labels)
    return obj


def make_active(obj):
    for other in bpy.data.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def steps():
    """The test as a generator: each yield waits that many seconds (run from a timer)."""
    window, area, region = view3d()
    small = yield from set_up(window, area, region)
    yield from cancel_long_run(window, area, region)
    yield from finish_and_undo(window, area, region, small)
    yield from redo_keep_segments(window, area, region)

    # 4. Auto-segment runs modally; Esc cancels it and leaves the scene and the settings as they were.
    yield from auto_segment_cancel(window, area, region, bpy.data.objects["Small"])

    # 5. The panel, for the README.
    if screenshot_path:
        yield from show_segrefine_tab(window, area)
        sidebar = next(region for region in area.regions if region.type == 'UI')
        yield from save_screenshot(window, area, screenshot_path, sidebar, height=330)


def set_up(window, area, region):
    """Two icospheres to refine (Big active, a long run; Small beside it), the sidebar shown and the splash screen
    closed, then an undo step; returns Small."""
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    settings = bpy.context.scene.segrefine
    settings.segmentation_source, settings.attribute_name = 'ATTRIBUTE', "parts"
    settings.vanishing_depth = 0.1  # Small's disc (six faces, 0.3 deep) is below it and vanishes
    big = make_object("Big", 6)
    small = make_object("Small", 3)
    small.location.x = 3.0
    make_active(big)
    settings.max_steps, settings.reinit_interval = 5000, 5
    area.spaces.active.show_region_ui = True
    window.event_simulate(type='ESC', value='PRESS')  # closes the splash screen
    window.event_simulate(type='ESC', value='RELEASE')
    yield 0.5
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo_push(message="segrefine test set-up")
    return small


def cancel_long_run(window, area, region):
    """1. A long run: progress advances, the preview updates, Esc cancels, nothing changed."""
    # The core may converge in well under a second: slow its progress callbacks (in the worker thread, GIL released)
    # so that there is time to watch the progress and press Esc.
    original_run = segrefine.jobs.Job.run

    def slow_run(job, progress=None):
        def slowed(fraction, curves):
            time.sleep(0.25)
            return progress(fraction, curves)
        return original_run(job, slowed if progress else None)
    segrefine.jobs.Job.run = slow_run
    before = snapshot()
    with bpy.context.temp_override(window=window, area=area, region=region):
        status = bpy.ops.segrefine.refine('INVOKE_DEFAULT')
    if status != {'RUNNING_MODAL'}:
        fail("the operator did not start modally: %s" % status)
    yield from watch_progress(segrefine.refine_modal.modal_state)
    check_layout(window, area, [segrefine.ui.SEGREFINE_PT_main])
    window.event_simulate(type='ESC', value='PRESS')
    window.event_simulate(type='ESC', value='RELEASE')
    start = time.monotonic()
    while segrefine.refine_modal.modal_state["running"] and time.monotonic() - start < 10:
        yield 0.1
    if segrefine.refine_modal.modal_state["running"]:
        fail("Esc did not cancel the run")
    if snapshot() != before:
        fail("the cancelled run changed the scene")
    log("Esc cancelled after %.2f s; the scene is unchanged" % (time.monotonic() - start))
    segrefine.jobs.Job.run = original_run


def watch_progress(state):
    """Wait until the running refinement's `state` shows progress advancing and the preview updated and drawn."""
    fractions, updates = [], []
    start = time.monotonic()
    while time.monotonic() - start < TIMEOUT:
        yield 0.2
        fractions.append(state["fraction"])
        updates.append(state["preview_updates"])
        if not state["running"]:
            fail("the run ended before Esc (make it longer)")
        if len(set(fractions)) >= 3 and updates[-1] >= 2 and state["draws"] >= 1:
            break
    else:
        fail("progress %s / preview updates %s did not advance in %d s" % (fractions[-5:], updates[-5:], TIMEOUT))
    log("progress advanced %s, preview updated %d times, drawn %d times, %d points"
        % ([round(f, 3) for f in sorted(set(fractions))[:5]], updates[-1], state["draws"], state["preview_points"]))


def finish_and_undo(window, area, region, small):
    """2. A short run finishes, creates outputs, and ed.undo removes them."""
    bpy.context.scene.segrefine.max_steps = -1
    make_active(small)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo_push(message="segrefine select small")
    before = snapshot()
    seconds = yield from click(window, area, region, bpy.ops.segrefine.refine, segrefine.refine_modal.modal_state)
    if "Small_segrefine" not in bpy.data.objects:
        fail("the finished run made no curve object")
    if not any(group.name.startswith("segrefine_") for group in bpy.data.objects["Small"].vertex_groups):
        fail("the finished run made no vertex groups")
    log("finished run in %.2f s: %d splines" % (seconds,
                                               len(bpy.data.objects["Small_segrefine"].data.splines)))
    summary = segrefine.outputs.last_results(small)
    if summary is None or summary["vanished"] != ["2"] or summary["segments_before"] != 3:
        fail("the results do not name the vanished segment 2: %s" % summary)
    yield 0.3
    check_layout(window, area, segrefine.ui.classes)
    log("results: %s" % "; ".join(text for text, _ in segrefine.results.rows(summary)))

    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo()
    yield 0.3
    after = snapshot()
    if after != before:
        fail("ed.undo did not restore the scene before the run: %s" % sorted(
            (key, before.get(key), after.get(key)) for key in set(before) | set(after)
            if before.get(key) != after.get(key)))
    log("ed.undo restored the scene")


def redo_keep_segments(window, area, region):
    """3. The redo panel offers the artist's options; changing one there runs again with it."""
    yield from click(window, area, region, bpy.ops.segrefine.refine, segrefine.refine_modal.modal_state)
    operator = bpy.context.window_manager.operators[-1]
    if operator.bl_idname != "SEGREFINE_OT_refine":
        fail("the finished run is not the last operator (no redo panel): %s" % operator.bl_idname)
    shown = [name for name in operator.properties.bl_rna.properties.keys()
             if name != "rna_type" and not operator.properties.bl_rna.properties[name].is_hidden]
    if {"objects", "synchronous"} & set(shown) or not {"criterion", "balloon", "keep_segments"} <= set(shown):
        fail("the redo panel shows %s" % shown)
    operator.properties.keep_segments = True
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo_redo()
    yield 0.3
    summary = segrefine.outputs.last_results(bpy.data.objects["Small"])
    if summary is None or summary["vanished"] or len(bpy.data.objects) != 3:
        fail("redo with Keep Segments kept no segment: %s" % summary)
    log("redo with Keep Segments: segments %d -> %d" % (summary["segments_before"], summary["segments_after"]))


def click(window, area, region, operator, state):
    """Run `operator` as a click on its button does (invoked, registered for the redo panel, one undo step) and wait
    until `state` says it ended; returns the seconds it took."""
    with bpy.context.temp_override(window=window, area=area, region=region):
        operator('INVOKE_DEFAULT', True)
    start = time.monotonic()
    while state["running"] and time.monotonic() - start < TIMEOUT:
        yield 0.2
    return time.monotonic() - start


class SlowSdf:
    """The compiled module with a segment_sdf that takes a few seconds more (time to press Esc)."""

    def __init__(self, module):
        self.module = module

    def __getattr__(self, name):
        return getattr(self.module, name)

    def segment_sdf(self, *args, **kwargs):
        time.sleep(3.0)
        return self.module.segment_sdf(*args, **kwargs)


def auto_segment_cancel(window, area, region, obj):
    settings = bpy.context.scene.segrefine
    settings.segmentation_source, settings.attribute_name = 'MATERIAL', ""
    obj_name = obj.name  # undo steps replace the object's Python reference
    make_active(obj)
    segrefine.native.set_module(SlowSdf(segrefine.native.get()))
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo_push(message="segrefine auto-segment set-up")
    before = snapshot()
    with bpy.context.temp_override(window=window, area=area, region=region):
        status = bpy.ops.segrefine.auto_segment('INVOKE_DEFAULT', True)
    if status != {'RUNNING_MODAL'}:
        fail("Auto-segment did not start modally: %s" % status)
    yield 1.0
    if not segrefine.auto_segmentation.auto_state["running"]:
        fail("Auto-segment ended before Esc")
    check_layout(window, area, [segrefine.ui.SEGREFINE_PT_auto_segment])
    window.event_simulate(type='ESC', value='PRESS')
    window.event_simulate(type='ESC', value='RELEASE')
    yield 0.3
    if segrefine.auto_segmentation.auto_state["running"]:
        fail("Esc did not cancel Auto-segment")
    yield 3.0  # the abandoned SDF call ends meanwhile: its result must not reach the scene
    if snapshot() != before or (settings.segmentation_source, settings.attribute_name) != ('MATERIAL', ""):
        fail("the cancelled Auto-segment changed the scene or the settings")
    log("Esc cancelled Auto-segment; the scene and the settings are unchanged")
    seconds = yield from click(window, area, region, bpy.ops.segrefine.auto_segment,
                               segrefine.auto_segmentation.auto_state)
    segrefine.native.set_module(None)
    if "segrefine_initial" not in bpy.data.objects[obj_name].data.attributes \
            or settings.attribute_name != "segrefine_initial":
        fail("the finished Auto-segment wrote no segrefine_initial or did not make it the Source")
    log("Auto-segment finished in %.1f s" % seconds)


def check_layout(window, area, panels):
    """No text of `panels` is cut off at the sidebar's width, for every segmentation and colour source."""
    sidebar = next(region for region in area.regions if region.type == 'UI')
    settings = bpy.context.scene.segrefine
    kept = settings.segmentation_source, settings.colour_source
    with bpy.context.temp_override(window=window, area=area, region=sidebar):
        context = bpy.context
        if bpy.app.version[:2] == (3, 4):
            wrong = layout_check.disagreements(context, sidebar.width)
            if wrong:
                fail("the layout check disagrees with what Blender 3.4 shows for %s" % wrong)
        cut = set()
        for source in ('FACE_MAPS', 'ATTRIBUTE', 'MATERIAL', 'FACE_SETS', 'SELECTION', 'VERTEX_GROUP',
                       'COLOUR_REGIONS', 'CURVE'):
            for colours in ('NONE', 'ATTRIBUTE', 'IMAGE'):
                settings.segmentation_source, settings.colour_source = source, colours
                for panel in panels:
                    if not hasattr(panel, "poll") or panel.poll(context):
                        cut |= {(panel.__name__,) + item[:1] + tuple(round(x) for x in item[1:3]) + item[3:]
                                for item in layout_check.truncated(panel, context, sidebar.width)}
        settings.segmentation_source, settings.colour_source = kept
    if cut:
        fail("cut off at the sidebar's width of %d px: %s" % (sidebar.width, sorted(cut)))
    log("no text of %d panels is cut off at the sidebar's width of %d px"
        % (len(panels), sidebar.width))


def setup():
    log("Blender %s, Python %s, core: %s" % (bpy.app.version_string, sys.version.split()[0],
                                             segrefine.native.describe()))


run(steps, setup)
