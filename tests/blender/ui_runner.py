# SPDX-License-Identifier: GPL-3.0-or-later
"""The frame of the tests in Blender's real interface (under Xvfb): the staged add-on registered, the test a
generator whose every yield waits that many seconds (run from a timer, so the interface keeps drawing and handling
events), exit code 0 when it ends, 1 with the reason on a failed check or an exception."""
import os
import sys
import traceback

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.environ.get("SEGREFINE_ADDON_PATH", os.path.join(HERE, "..", "..", "build", "addon")))
sys.path.insert(0, HERE)
import segrefine  # noqa: E402

NAME = os.path.splitext(os.path.basename(sys.argv[sys.argv.index("--python") + 1]))[0] \
    if "--python" in sys.argv else "ui"


def log(message):
    print("%s: %s" % (NAME, message), flush=True)


def fail(message):
    log("FAILED: " + message)
    os._exit(1)


def view3d():
    """(window, 3D viewport area, its main region)."""
    window = bpy.context.window_manager.windows[0]
    for area in window.screen.areas:
        if area.type == 'VIEW_3D':
            return window, area, next(region for region in area.regions if region.type == 'WINDOW')
    fail("no 3D viewport")


def show_segrefine_tab(window, area):
    """Show the sidebar with the segrefine tab (a generator: it waits for the redraw)."""
    area.spaces.active.show_region_ui = True
    sidebar = next(region for region in area.regions if region.type == 'UI')
    try:
        sidebar.active_panel_category = "segrefine"  # Blender 4.1+
    except (AttributeError, TypeError, ValueError):
        # Older: click the tab. Tabs stack from the top of the sidebar's right edge: Item, Tool, View, segrefine
        # (factory settings, UI scale 1: the fourth tab's middle is about 172 px below the top).
        x, y = sidebar.x + sidebar.width - 10, sidebar.y + sidebar.height - 172
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        yield 0.3
        window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
        window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x - 100, y=y)
    for region in area.regions:
        region.tag_redraw()
    yield 0.5


def save_screenshot(window, area, path, box, height=None):
    """Save the part of the window that `box` (a region or an area) covers as a PNG at `path`, only its top
    `height` pixels if given (a generator: it waits for the screenshot)."""
    path = os.path.abspath(path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    full = path + ".full.png"
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot(filepath=full)
    yield 0.2
    image = bpy.data.images.load(full)
    width, full_height = image.size
    pixels = np.empty(width * full_height * image.channels, np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(full_height, width, image.channels)
    bpy.data.images.remove(image)
    top = box.y + box.height  # window-relative, as the screenshot
    crop = pixels[max(box.y, top - (height or box.height)):top, box.x:box.x + box.width]
    picture = bpy.data.images.new(os.path.basename(path), crop.shape[1], crop.shape[0], alpha=True)
    picture.pixels.foreach_set(crop.ravel())
    picture.filepath_raw = path
    picture.file_format = 'PNG'
    picture.save()
    bpy.data.images.remove(picture)
    os.remove(full)
    log("saved %s (%d x %d)" % (path, crop.shape[1], crop.shape[0]))


def run(steps, setup=None):
    """Register the add-on, call `setup()`, then run the generator `steps()` from a timer."""
    try:
        segrefine.register()
        if setup is not None:
            setup()
        runner = steps()

        def tick():
            try:
                return next(runner)
            except StopIteration:
                log("OK")
                os._exit(0)
            except Exception:
                traceback.print_exc()
                fail("exception in the test")
        bpy.app.timers.register(tick, first_interval=1.0)
    except Exception:
        traceback.print_exc()
        fail("set-up failed")
