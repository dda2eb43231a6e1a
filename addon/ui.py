# SPDX-License-Identifier: GPL-3.0-or-later
"""The View3D sidebar tab "segrefine": the main panel (what is refined, from what, towards what) and its sub-panels
Auto-segment, Results, Flow and Display. Every label fits the sidebar's default width (tests/blender/ui_modal.py
checks it)."""
import time

import blf
import bpy

from . import auto_segmentation, jobs, mesh_input, native, outputs, properties, refine_modal, results


class SegrefinePanelMixin:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "segrefine"


class SegrefineSubPanel(SegrefinePanelMixin):
    bl_parent_id = "SEGREFINE_PT_main"
    bl_options = {'DEFAULT_CLOSED'}


def split_layout(layout):
    layout.use_property_split = True
    layout.use_property_decorate = False
    return layout


def use_interface_font(context):
    """Set blf's default font to the size of the interface's labels; returns the interface unit (UI_UNIT_X)."""
    style = context.preferences.ui_styles[0]
    points = getattr(style, "widget_label", style.widget).points  # widget_label until Blender 4.0
    scale = context.preferences.system.ui_scale
    if bpy.app.version < (4, 0, 0):
        blf.size(0, points * scale, 72)
    else:
        blf.size(0, points * scale)
    return 20 * scale


def wrapped_label(layout, context, text, icon='NONE', indent=0):
    """`text` in as many lines as it needs to fit the region's width (Blender does not wrap labels); `indent`: the
    enclosing boxes."""
    unit = use_interface_font(context)
    width = context.region.width - (2.8 + indent + (icon != 'NONE')) * unit  # tabs, margins, boxes, icon
    lines = []
    for word in text.split():
        if lines and blf.dimensions(0, lines[-1] + " " + word)[0] <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    column = layout.column(align=True)
    for index, line in enumerate(lines):
        column.label(text=line, icon=icon if index == 0 else 'BLANK1' if icon != 'NONE' else 'NONE')


def objects_line(context):
    """What Refine acts on, in a few words: the first object's name and how many more."""
    objects = jobs.target_objects(context)
    if not objects:
        return "No mesh selected"
    return objects[0].name + (" + %d more" % (len(objects) - 1) if len(objects) > 1 else "")


class SEGREFINE_PT_main(SegrefinePanelMixin, bpy.types.Panel):
    bl_label = "Segmentation Refinement"

    def draw(self, context):
        layout = split_layout(self.layout)
        settings = context.scene.segrefine
        obj = context.active_object
        mesh = obj.data if obj is not None and obj.type == 'MESH' else None
        if not native.is_available():
            wrapped_label(layout, context, native.describe(), icon='ERROR')

        split = layout.split(factor=0.4)
        heading = split.row()
        heading.alignment = 'RIGHT'
        heading.label(text="Objects")
        split.label(text=objects_line(context), icon='OBJECT_DATA')

        column = layout.column()
        column.prop(settings, "segmentation_source")
        source = settings.segmentation_source
        if source == 'ATTRIBUTE':
            column.prop(settings, "attribute_name")
        elif source == 'VERTEX_GROUP':
            if obj is not None:
                column.prop_search(settings, "vertex_group", obj, "vertex_groups")
            else:
                column.prop(settings, "vertex_group")
        elif source == 'CURVE':
            column.prop(settings, "region_curve")
        elif source == 'FACE_SETS' and bpy.app.version < (3, 5, 0):
            column.label(text="Needs Blender 3.5+", icon='ERROR')

        column = layout.column()
        column.prop(settings, "mesh_source")
        modifiers = mesh_input.active_modifiers(obj) if mesh is not None else ()
        if modifiers:
            column.label(text=("Applies " if settings.mesh_source == 'EVALUATED' else "Ignores ")
                         + ", ".join(modifiers), icon='MODIFIER')

        column = layout.column()
        column.prop(settings, "criterion")
        column.prop(settings, "colour_source")
        if settings.colour_source == 'ATTRIBUTE':
            column.prop(settings, "colour_attribute")
        elif settings.colour_source == 'IMAGE':
            column.template_ID(settings, "image", open="image.open")

        layout.use_property_split = False
        state = refine_modal.modal_state
        if state["running"]:
            column = layout.column(align=True)
            column.label(text="%s: %d%%" % (state["object"], 100 * state["fraction"]), icon='TIME')
            if hasattr(column, "progress"):  # Blender 4.0+
                column.progress(factor=state["fraction"], type='BAR')
            column.label(text="Esc cancels", icon='CANCEL')
            return
        row = layout.row()
        row.scale_y = 1.4
        row.operator("segrefine.refine", icon='PLAY')
        column = layout.column(align=True)
        column.operator("segrefine.cut", text="Cut into Objects", icon='MOD_EXPLODE').mode = 'OBJECTS'
        column.operator("segrefine.cut", text="Cut Mesh", icon='MOD_BOOLEAN').mode = 'MESH'
        layout.operator("segrefine.select_problems", icon='VIEWZOOM')


class SEGREFINE_PT_auto_segment(SegrefineSubPanel, bpy.types.Panel):
    bl_label = "Auto-segment"

    def draw(self, context):
        layout = split_layout(self.layout)
        settings = context.scene.segrefine
        layout.prop(settings, "auto_segments")
        layout.prop(settings, "auto_smoothing")
        state = auto_segmentation.auto_state
        if state["running"]:
            column = layout.column(align=True)
            column.label(text="%s: %.0f s" % (state["object"], time.monotonic() - state["started"]), icon='TIME')
            column.label(text="Esc cancels", icon='CANCEL')
        else:
            layout.operator("segrefine.auto_segment", icon='MOD_EXPLODE')
            layout.label(text="Closed meshes only", icon='INFO')


class SEGREFINE_PT_results(SegrefineSubPanel, bpy.types.Panel):
    bl_label = "Results"
    bl_options = set()

    @classmethod
    def poll(cls, context):
        return outputs.last_results(context.active_object) is not None

    def draw(self, context):
        summary = outputs.last_results(context.active_object)
        box = self.layout.box()
        for text, icon in results.rows(summary):
            wrapped_label(box, context, text, icon, indent=1)


class SEGREFINE_PT_flow(SegrefineSubPanel, bpy.types.Panel):
    bl_label = "Flow"

    def draw(self, context):
        layout = split_layout(self.layout)
        settings = context.scene.segrefine
        for name in ("scheme", "band_rings", "reinit_interval"):
            layout.prop(settings, name)
        properties.draw_automatic(layout, settings, "max_steps")
        properties.draw_automatic(layout, settings, "gamma")
        layout.prop(settings, "balloon")
        segments = layout.column(heading="Segments")
        segments.prop(settings, "keep_segments", text="Keep All")
        vanishing = layout.row()
        vanishing.active = not settings.keep_segments
        vanishing.prop(settings, "vanishing_depth")
        if native.is_available():
            layout.label(text=native.describe())


class SEGREFINE_PT_display(SegrefineSubPanel, bpy.types.Panel):
    bl_label = "Display"

    def draw(self, context):
        for name in ("live_preview", "curve_thickness"):
            split_layout(self.layout).prop(context.scene.segrefine, name)


classes = (SEGREFINE_PT_main, SEGREFINE_PT_auto_segment, SEGREFINE_PT_results, SEGREFINE_PT_flow,
           SEGREFINE_PT_display)

register, unregister = bpy.utils.register_classes_factory(classes)
