# SPDX-License-Identifier: GPL-3.0-or-later
"""Runs the refine operator from an installed segrefine package, not from the source tree:

    blender -b --factory-startup --python tests/blender/extension_smoke.py                 (4.2+: after
        `blender --command extension install-file -r user_default -e segrefine-*.zip`)
    blender -b --factory-startup --python tests/blender/extension_smoke.py -- --legacy ZIP  (3.4: installs the zip)

Use a throw-away user profile (BLENDER_USER_RESOURCES on 4.2+, BLENDER_USER_SCRIPTS on 3.4). Exits 0 when the
operator finished and made its outputs."""
import sys

import addon_utils
import bmesh
import bpy
import numpy as np

arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if arguments[:1] == ["--legacy"]:
    bpy.ops.preferences.addon_install(filepath=arguments[1])
    module_name = "segrefine"
else:
    module_name = "bl_ext.user_default.segrefine"
addon_utils.enable(module_name, default_set=True)
package = sys.modules.get(module_name)
if package is None or not hasattr(bpy.ops.segrefine, "refine"):
    print("extension_smoke: the extension %s is not enabled" % module_name)
    sys.exit(1)
print("extension_smoke: %s from %s (%s)" % (module_name, package.__file__, package.native.describe()))
mesh = bpy.data.meshes.new("Probe")
bm = bmesh.new()
bmesh.ops.create_icosphere(bm, subdivisions=3, radius=1.0)
bm.to_mesh(mesh)
bm.free()
obj = bpy.data.objects.new("Probe", mesh)
bpy.context.scene.collection.objects.link(obj)
for other in bpy.context.scene.objects:  # the operator acts on the selected meshes: the probe only
    other.select_set(other is obj)
bpy.context.view_layer.objects.active = obj
centres = np.empty(len(mesh.polygons) * 3, np.float32)
mesh.polygons.foreach_get("center", centres)
attribute = mesh.attributes.new("parts", 'INT', 'FACE')
attribute.data.foreach_set("value", (centres.reshape(-1, 3)[:, 2] > 0.2).astype(np.int32))
settings = bpy.context.scene.segrefine
settings.segmentation_source, settings.attribute_name, settings.max_steps = 'ATTRIBUTE', "parts", 20
status = bpy.ops.segrefine.refine()
ok = status == {'FINISHED'} and "Probe_segrefine" in bpy.data.objects and "segrefine_labels" in mesh.attributes
print("extension_smoke: %s %s" % (status, "OK" if ok else "FAILED"))
sys.exit(0 if ok else 1)
