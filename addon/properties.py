# SPDX-License-Identifier: GPL-3.0-or-later
"""All settings in one PropertyGroup on the Scene: `scene.segrefine`.

Labels are short (they fit the sidebar's default width); descriptions say everything. No setting is animatable.
Gamma and Max Steps have an automatic value (0 and -1, the core's); `gamma_automatic` and `max_steps_automatic`
show it as a checkbox and are derived from the value, so scripts set the value alone.
"""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import blender_io, pipeline

CRITERIA = (
    ("CONCAVITY", "Concavity", "Boundaries move to concave creases (the minima rule)"),
    ("COLOUR", "Colour", "Boundaries move to colour edges (colour attribute or image texture)"),
    ("CONSTRICTION", "Constriction", "Curvature flow: each curve settles at its narrowest place"),
)
SCHEMES = (
    ("SEMI_IMPLICIT", "Semi-implicit", "A sparse solve per step: large stable steps"),
    ("EXPLICIT", "Explicit", "The paper's explicit steps, clamped by the stability bound"),
)
# The core's defaults (pipeline.default_options reads them from the compiled module).
_defaults = pipeline.default_options()
_limits = {name: dict(min=spec[1], max=spec[2]) for name, spec in pipeline.OPTION_SPECS.items() if spec[0] is int}
STATIC = dict(options=set())  # not animatable


def automatic_checkbox(name, automatic, manual):
    """A checkbox that is on when `name` holds its automatic value; unticking it sets `manual`."""
    def get(self):
        return getattr(self, name) == automatic

    def set(self, value):
        setattr(self, name, automatic if value else manual)
    return BoolProperty(name="Automatic", description="Let the core choose %s from the mesh" % name.replace("_", " "),
                        get=get, set=set, **STATIC)


def draw_automatic(layout, owner, name):
    """`name` under its own label: an "Automatic" checkbox, and the value's field when it is not automatic."""
    column = layout.column(heading=SegrefineSettings.__annotations__[name].keywords["name"])
    column.prop(owner, name + "_automatic")
    if not getattr(owner, name + "_automatic"):
        column.prop(owner, name, text="")


# Face attributes Blender keeps for itself (4.0+): smooth shading, and the material index (Source: Materials).
BLENDER_FACE_ATTRIBUTES = ("sharp_face", "material_index")


def usable_face_attributes(self, context, text):
    """The face attributes that can be a segmentation: INT (labels) and BOOLEAN (a region), not Blender's own."""
    mesh = _active_mesh(context)
    return [] if mesh is None else [
        (a.name, "%s face attribute" % a.data_type.capitalize()) for a in mesh.attributes
        if a.domain == 'FACE' and a.data_type in ('INT', 'BOOLEAN') and not a.name.startswith(".")
        and a.name not in BLENDER_FACE_ATTRIBUTES and text.lower() in a.name.lower()]


def usable_colour_attributes(self, context, text):
    """The colour attributes the colour criterion reads: point or face corner, byte or float."""
    mesh = _active_mesh(context)
    return [] if mesh is None else [
        (a.name, "%s %s colour" % (a.domain.capitalize(), "byte" if a.data_type == 'BYTE_COLOR' else "float"))
        for a in mesh.attributes if a.data_type in ('FLOAT_COLOR', 'BYTE_COLOR')
        and a.domain in ('POINT', 'CORNER') and not a.name.startswith(".") and text.lower() in a.name.lower()]


def _active_mesh(context):
    obj = context.active_object
    return obj.data if obj is not None and obj.type == 'MESH' else None


def _search(function):
    return dict(search=function) if bpy.app.version >= (3, 3, 0) else {}


class SegrefineSettings(bpy.types.PropertyGroup):
    segmentation_source: EnumProperty(
        name="Source", description="Where the initial segmentation comes from",
        items=blender_io.SEGMENTATION_SOURCES, default='FACE_MAPS', **STATIC)
    attribute_name: StringProperty(
        name="Attribute", description="INT face attribute (labels) or BOOLEAN face attribute (a region)",
        **_search(usable_face_attributes), **STATIC)
    vertex_group: StringProperty(name="Group", description="Vertex group used as the initial region", **STATIC)
    colour_source: EnumProperty(
        name="Colours", description="Colours for the colour criterion and for colour regions",
        items=blender_io.COLOUR_SOURCES, default='NONE', **STATIC)
    colour_attribute: StringProperty(
        name="Attribute", description="Colour attribute (point or face corner) for the colour criterion",
        **_search(usable_colour_attributes), **STATIC)
    image: PointerProperty(name="Image", type=bpy.types.Image,
                           description="Image texture sampled through the active UV map", **STATIC)
    region_curve: PointerProperty(
        name="Curve", type=bpy.types.Object, poll=lambda self, obj: obj.type == 'CURVE',
        description="A closed curve drawn on the surface; the region it encloses (the smaller side) is the initial "
                    "region, the rest unlabelled (use the balloon to grow or shrink it)", **STATIC)
    mesh_source: EnumProperty(
        name="Mesh", description="Which mesh to refine: the evaluated one (modifiers applied, what the viewport "
        "shows) or the object's base mesh. Either way lengths are measured in world space (the object's scale "
        "applied)", items=blender_io.MESH_SOURCES, default='EVALUATED', **STATIC)
    criterion: EnumProperty(name="Criterion", description="What the boundaries are attracted to",
                            items=CRITERIA, default=_defaults["criterion"].upper(), **STATIC)
    scheme: EnumProperty(name="Scheme", description="Time stepping of the flow", items=SCHEMES,
                         default=_defaults["scheme"].upper(), **STATIC)
    band_rings: IntProperty(name="Band", description="Width of the narrow band around the curves, in rings of "
                            "faces", default=_defaults["band_rings"], **_limits["band_rings"], soft_max=20, **STATIC)
    reinit_interval: IntProperty(name="Reinit", description="Steps between reinitialisations of the distance "
                                 "functions", default=_defaults["reinit_interval"], **_limits["reinit_interval"],
                                 soft_max=100, **STATIC)
    max_steps: IntProperty(name="Max Steps",
                           description="Hard cap on the number of flow steps; -1 = automatic, a safety net that runs "
                                       "end before (they stop when the boundaries settle); 0 = no flow",
                           default=_defaults["max_steps"], **_limits["max_steps"], soft_max=10000, **STATIC)
    max_steps_automatic: automatic_checkbox("max_steps", -1, 1000)
    gamma: FloatProperty(name="Gamma", description="Concavity sensitivity (Eq. 5); 0 = automatic, scale-free",
                         default=_defaults["gamma"], min=0.0, soft_max=100.0, **STATIC)
    gamma_automatic: automatic_checkbox("gamma", 0.0, 1.0)
    balloon: FloatProperty(name="Balloon", description="Balloon force nu: positive grows the segments, negative "
                           "shrinks them (Figs. 7-8)", default=_defaults["balloon"], soft_min=-1.0, soft_max=1.0,
                           **STATIC)
    keep_segments: BoolProperty(name="Keep Segments", description="Never let a segment vanish",
                                default=_defaults["keep_segments"], **STATIC)
    curve_thickness: FloatProperty(name="Thickness", description="Bevel radius of the output curves, in percent "
                                   "of the object's bounding-box diagonal (the same look at any scale or resolution)",
                                   default=0.4, min=0.0, soft_max=2.0, subtype='PERCENTAGE', **STATIC)
    live_preview: BoolProperty(name="Live Preview", description="Draw the curves in the viewport while the flow "
                               "runs", default=True, **STATIC)
    auto_segments: IntProperty(name="Segments", description="Number of SDF clusters for Auto-segment", default=5,
                               min=2, max=100, **STATIC)
    auto_smoothing: FloatProperty(name="Smoothing", description="SDF smoothing for Auto-segment", default=0.26,
                                  min=0.0, max=1.0, **STATIC)


# The settings the refine operator's redo panel offers.
REDO_OPTIONS = ("criterion", "balloon", "keep_segments", "max_steps", "gamma")


def operator_property(name):
    """Setting `name` as an operator property that is not remembered between runs (it defaults to the panel's)."""
    deferred = SegrefineSettings.__annotations__[name]
    keywords = dict(deferred.keywords)
    if "get" not in keywords:
        keywords["options"] = {'SKIP_SAVE'}
    return deferred.function(**keywords)


SETTING_NAMES = ("segmentation_source", "attribute_name", "vertex_group", "colour_source", "colour_attribute",
                 "image", "criterion", "scheme", "band_rings", "reinit_interval", "max_steps", "gamma", "balloon",
                 "keep_segments", "curve_thickness", "live_preview", "auto_segments", "auto_smoothing",
                 "region_curve", "mesh_source")


def default_settings():
    """The PropertyGroup's defaults as a plain dict (for scripts that do not touch the scene)."""
    properties = SegrefineSettings.__annotations__  # deferred properties: readable before registration
    return {name: properties[name].keywords.get("default", None if properties[name].function is PointerProperty
                                                 else "") for name in SETTING_NAMES}


def settings_dict(settings):
    """scene.segrefine as a plain dict: the operator, the CLI and tests all pass such a dict."""
    return {name: getattr(settings, name) for name in SETTING_NAMES}


def refine_options(settings):
    """The core's keyword options from a settings dict."""
    return pipeline.validate_options({
        "criterion": settings["criterion"].lower(), "scheme": settings["scheme"].lower(),
        "band_rings": settings["band_rings"], "reinit_interval": settings["reinit_interval"],
        "max_steps": settings["max_steps"], "gamma": settings["gamma"], "balloon": settings["balloon"],
        "keep_segments": settings["keep_segments"]})


classes = (SegrefineSettings,)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.segrefine = PointerProperty(type=SegrefineSettings)


def unregister():
    del bpy.types.Scene.segrefine
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
