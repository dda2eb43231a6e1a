# SPDX-License-Identifier: GPL-3.0-or-later
"""segrefine.cut's undo step in Blender's real interface (under Xvfb; ed.undo needs a window):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup -noaudio --python tests/blender/ui_cut.py

Cuts a sphere into objects from the panel's operator and checks that one ed.undo removes every new object and
datablock and leaves the scene as before. Exits 0 on success, 1 on a failed check. Env SEGREFINE_ADDON_PATH: the
staged add-on (build/addon).
"""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from helpers import polygon_centres, set_face_int_attribute, snapshot, sphere_object  # noqa: E402
from ui_runner import fail, log, run, view3d  # noqa: E402


def steps():
    window, area, region = view3d()
    override = {"window": window, "area": area, "region": region}
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    obj = sphere_object("Ball", subdivisions=3)
    set_face_int_attribute(obj, "parts", (polygon_centres(obj)[:, 2] > 0.2).astype(np.int32))
    settings = bpy.context.scene.segrefine
    settings.segmentation_source = 'ATTRIBUTE'
    settings.attribute_name = "parts"
    settings.criterion = 'CONSTRICTION'
    settings.max_steps = 100
    yield 0.5
    with bpy.context.temp_override(**override):
        bpy.ops.ed.undo_push(message="segrefine cut set-up")
    before = snapshot()
    with bpy.context.temp_override(**override):
        # The third argument pushes the undo step, as a click on the panel's button does.
        status = bpy.ops.segrefine.cut('INVOKE_DEFAULT', True, mode='OBJECTS')
    if status != {'FINISHED'}:
        fail("the cut did not finish: %s" % status)
    made = sorted(o.name for o in bpy.data.objects if o.name.startswith("Ball_"))
    if made != ["Ball_0", "Ball_1"]:
        fail("expected Ball_0 and Ball_1, got %s" % made)
    log("cut into %s" % ", ".join(made))
    yield 0.3
    with bpy.context.temp_override(**override):
        bpy.ops.ed.undo()
    yield 0.3
    after = snapshot()
    if after != before:
        fail("ed.undo did not restore the scene before the cut: %s" % sorted(
            key for key in set(before) | set(after) if before.get(key) != after.get(key)))
    log("ed.undo removed the new objects")


run(steps)
