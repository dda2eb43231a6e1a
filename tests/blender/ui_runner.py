# SPDX-License-Identifier: GPL-3.0-or-later
"""The frame of the tests in Blender's real interface (under Xvfb): the staged add-on registered, the test a
generator whose every yield waits that many seconds (run from a timer, so the interface keeps drawing and handling
events), exit code 0 when it ends, 1 with the reason on a failed check or an exception."""
import os
import sys
import traceback

import bpy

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
