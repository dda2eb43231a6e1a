# SPDX-License-Identifier: GPL-3.0-or-later
"""`segrefine.refine`: the panel's Refine button, `bpy.ops.segrefine.refine()` from scripts and the redo panel.

Invoked in the UI it runs modally (refine_modal.py); executed, in background mode or with `synchronous`, it runs
jobs.run_synchronously. Either way the outputs are written only once every object's run has succeeded.
"""
import bpy
from bpy.props import BoolProperty, StringProperty

from . import jobs, native, properties
from .auto_segmentation import auto_state
from .operator_utils import error_message, expected_errors
from .refine_modal import RefineModal, modal_state


class SEGREFINE_OT_refine(RefineModal, bpy.types.Operator):
    bl_idname = "segrefine.refine"
    bl_label = "Refine Segmentation"
    bl_description = ("Refine the segmentation of the active (or every selected) mesh: boundaries become smooth "
                      "curves along concave creases, colour edges or constrictions")
    bl_options = {'REGISTER', 'UNDO'}

    objects: StringProperty(name="Objects", description="Comma-separated object names (default: the selection)",
                            options={'HIDDEN', 'SKIP_SAVE'})
    synchronous: BoolProperty(name="Synchronous", description="Run without the modal progress (scripts)",
                              default=False, options={'HIDDEN', 'SKIP_SAVE'})
    # The redo panel's options: unset, they take the panel's values (scene.segrefine).
    criterion: properties.operator_property("criterion")
    balloon: properties.operator_property("balloon")
    keep_segments: properties.operator_property("keep_segments")
    max_steps: properties.operator_property("max_steps")
    max_steps_automatic: properties.operator_property("max_steps_automatic")
    gamma: properties.operator_property("gamma")
    gamma_automatic: properties.operator_property("gamma_automatic")

    @classmethod
    def poll(cls, context):
        if context.mode not in ('OBJECT', 'EDIT_MESH'):
            cls.poll_message_set("Switch to Object or Edit Mode")
            return False
        if modal_state["running"] or auto_state["running"]:
            cls.poll_message_set("A refinement or Auto-segment is running (Esc cancels it)")
            return False
        if not jobs.target_objects(context):
            cls.poll_message_set("Select a mesh object")
            return False
        return True

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "criterion")
        layout.prop(self, "balloon")
        layout.prop(self, "keep_segments")
        properties.draw_automatic(layout, self, "max_steps")
        properties.draw_automatic(layout, self, "gamma")

    def settings(self, context):
        """The panel's settings with the redo panel's options that are set; the others show the panel's."""
        settings = properties.settings_dict(context.scene.segrefine)
        for name in properties.REDO_OPTIONS:
            if self.properties.is_property_set(name):
                settings[name] = getattr(self, name)
            else:
                setattr(self, name, settings[name])
        return settings

    def execute(self, context):
        settings = self.settings(context)
        try:
            objects = jobs.required_objects(context, self.objects)
            finished = jobs.run_synchronously(context, objects, settings)
        except native.cancelled_exception():
            self.report({'WARNING'}, "segrefine: cancelled")
            return {'CANCELLED'}
        except expected_errors() as error:
            self.report({'ERROR'}, error_message(error))
            return {'CANCELLED'}
        for level, text in jobs.result_messages(finished):
            self.report({level}, text)
        return {'FINISHED'}

    def invoke(self, context, event):
        if bpy.app.background or self.synchronous:
            return self.execute(context)
        settings = self.settings(context)
        try:
            objects = jobs.required_objects(context, self.objects)
            refine_jobs = jobs.prepare(objects, settings)
            native.require("refine")
        except expected_errors() as error:
            self.report({'ERROR'}, error_message(error))
            return {'CANCELLED'}
        return self.run_modal(context, refine_jobs, settings["live_preview"])
