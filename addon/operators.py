# SPDX-License-Identifier: GPL-3.0-or-later
"""The operators and their registration: `segrefine.refine` (refine_operator.py, modal in refine_modal.py),
`segrefine.auto_segment` (auto_segmentation.py), both modal in the UI (the core's work in a thread) and synchronous in
background mode, and `segrefine.select_problems` (here).

Operator -> settings dict -> plain functions (jobs.py: `prepare`, `refine_objects`, `write_all`): the same path
serves the panel, `bpy.ops.segrefine.refine()` from scripts and cli.py.
"""
import bpy

from .auto_segmentation import SEGREFINE_OT_auto_segment
from .mesh_input import mesh_problem, select_elements
from .operator_utils import error_message, expected_errors, poll_active_mesh
from .refine_operator import SEGREFINE_OT_refine


class SEGREFINE_OT_select_problems(bpy.types.Operator):
    bl_idname = "segrefine.select_problems"
    bl_label = "Select Problems"
    bl_description = ("Select the polygons, edges and vertices that keep the active mesh from being refined (zero-area "
                      "polygons, edges of more than two faces, vertices where separate fans meet) and enter Edit Mode")
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return poll_active_mesh(cls, context, ('OBJECT', 'EDIT_MESH'))

    def execute(self, context):
        obj = context.active_object
        source = context.scene.segrefine.mesh_source
        try:
            error, _ = mesh_problem(obj, source)
        except expected_errors() as failure:
            self.report({'ERROR'}, error_message(failure))
            return {'CANCELLED'}
        if error is None:
            self.report({'INFO'}, "segrefine: %s has nothing that keeps it from being refined" % obj.name)
            return {'FINISHED'}
        if not error.base_topology:
            self.report({'WARNING'}, "segrefine: %s: %s; these are elements of the evaluated mesh, which cannot be "
                                     "selected: apply the modifiers, or set Mesh to Base Mesh" % (obj.name, error))
            return {'CANCELLED'}
        select_elements(obj, error.polygons, error.edges, error.vertices)
        self.report({'WARNING'}, "segrefine: %s: selected %d polygons, %d edges, %d vertices: %s"
                    % (obj.name, len(error.polygons), len(error.edges), len(error.vertices), error))
        return {'FINISHED'}


classes = (SEGREFINE_OT_refine, SEGREFINE_OT_auto_segment, SEGREFINE_OT_select_problems)

register, unregister = bpy.utils.register_classes_factory(classes)
