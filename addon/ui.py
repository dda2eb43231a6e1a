# SPDX-License-Identifier: GPL-3.0-or-later
"""The View3D sidebar tab "segrefine"."""
import bpy

from . import blender_io, native, operators, results


class SegrefinePanelMixin:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "segrefine"


class SEGREFINE_PT_main(SegrefinePanelMixin, bpy.types.Panel):
    bl_label = "Segmentation Refinement"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.segrefine
        obj = context.active_object
        mesh = obj.data if obj is not None and obj.type == 'MESH' else None

        column = layout.column(align=True)
        column.prop(settings, "segmentation_source", text="Source")
        source = settings.segmentation_source
        if source == 'ATTRIBUTE':
            if mesh is not None:
                column.prop_search(settings, "attribute_name", mesh, "attributes", text="Attribute")
            else:
                column.prop(settings, "attribute_name")
        elif source == 'VERTEX_GROUP':
            if obj is not None:
                column.prop_search(settings, "vertex_group", obj, "vertex_groups", text="Group")
            else:
                column.prop(settings, "vertex_group")
        elif source == 'CURVE':
            column.prop(settings, "region_curve")
        elif source == 'FACE_SETS' and bpy.app.version < (3, 5, 0):
            column.label(text="Face sets need Blender 3.5+", icon='ERROR')
        layout.operator("segrefine.auto_segment", icon='MOD_EXPLODE')

        column = layout.column(align=True)
        column.prop(settings, "mesh_source")
        if obj is not None and mesh is not None:
            modifiers = blender_io.active_modifiers(obj)
            if settings.mesh_source == 'EVALUATED' and modifiers:
                column.label(text="Modifiers applied: " + ", ".join(modifiers), icon='MODIFIER')
            elif settings.mesh_source == 'BASE' and modifiers:
                column.label(text="Modifiers ignored: " + ", ".join(modifiers), icon='INFO')
            last = blender_io.last_run_mesh(obj)
            if last:
                column.label(text="Last run: " + last, icon='CHECKMARK')

        column = layout.column(align=True)
        column.prop(settings, "criterion")
        column.prop(settings, "colour_source")
        if settings.colour_source == 'ATTRIBUTE':
            if mesh is not None:
                column.prop_search(settings, "colour_attribute", mesh, "color_attributes", text="Attribute")
            else:
                column.prop(settings, "colour_attribute")
        elif settings.colour_source == 'IMAGE':
            column.template_ID(settings, "image", open="image.open")

        layout.prop(settings, "all_selected")
        row = layout.row()
        row.use_property_split = False
        row.scale_y = 1.4
        if operators.modal_state["running"]:
            row.label(text="Refining %s: %d%%  (Esc cancels)" % (operators.modal_state["object"],
                                                              100 * operators.modal_state["fraction"]))
            if hasattr(layout, "progress"):  # Blender 4.0+
                layout.progress(factor=operators.modal_state["fraction"], type='BAR')
        else:
            row.operator("segrefine.refine", icon='PLAY')
            layout.operator("segrefine.select_problems", icon='VIEWZOOM')
            row = layout.row(align=True)
            row.operator("segrefine.cut", text="Cut into Objects", icon='MOD_EXPLODE').mode = 'OBJECTS'
            row.operator("segrefine.cut", text="Cut Mesh", icon='MOD_BOOLEAN').mode = 'MESH'


class SEGREFINE_PT_parameters(SegrefinePanelMixin, bpy.types.Panel):
    bl_label = "Parameters"
    bl_parent_id = "SEGREFINE_PT_main"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.scene.segrefine
        for name in ("scheme", "band_rings", "reinit_interval", "max_steps", "gamma", "balloon", "keep_segments",
                     "curve_thickness", "live_preview", "auto_segments", "auto_smoothing"):
            layout.prop(settings, name)
        layout.label(text=native.describe())


class SEGREFINE_PT_results(SegrefinePanelMixin, bpy.types.Panel):
    bl_label = "Results"
    bl_parent_id = "SEGREFINE_PT_main"

    @classmethod
    def poll(cls, context):
        return blender_io.last_results(context.active_object) is not None

    def draw(self, context):
        summary = blender_io.last_results(context.active_object)
        box = self.layout.box()
        for label, text, icon in results.rows(summary):
            row = box.split(factor=0.4)
            row.label(text=label)
            row.label(text=text, icon=icon)
        for warning in summary["warnings"]:
            box.label(text=warning, icon='ERROR')


classes = (SEGREFINE_PT_main, SEGREFINE_PT_results, SEGREFINE_PT_parameters)

register, unregister = bpy.utils.register_classes_factory(classes)
