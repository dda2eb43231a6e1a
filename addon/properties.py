# SPDX-License-Identifier: GPL-3.0-or-later
"""All settings in one PropertyGroup on the Scene: `scene.segrefine`.

Labels are short (they fit the sidebar's default width); descriptions say everything. No setting is animatable.
Gamma and Max Steps have an automatic value (the core's); `gamma_automatic` and `max_steps_automatic` show it as a
checkbox and are derived from the value, so scripts set the value alone. The refine options' types, defaults, limits
and values are the core's (options.py); the add-on gives them labels, descriptions and soft limits.
"""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import colour_input, label_input, mesh_input, options

# The panel's names for the core's enum values.
VALUE_LABELS = {
    "concavity": ("Concavity", "Boundaries move to concave creases (the minima rule)"),
    "colour": ("Colour", "Boundaries move to colour edges (colour attribute or image texture)"),
    "constriction": ("Constriction", "Curvature flow: each curve settles at its narrowest place"),
    "semi_implicit": ("Semi-implicit", "A sparse solve per step: large stable steps"),
    "explicit": ("Explicit", "The paper's explicit steps, clamped by the stability bound"),
}
_schema = options.panel_schema()
STATIC = dict(options=set())  # not animatable


def option_property(name, label, description, **ui):
    """The setting of refine option `name`: its property type, default, hard limits and values come from the core's
    schema; `ui` adds soft limits."""
    option = _schema[name]
    keywords = dict(name=label, description=description, **ui, **STATIC)
    if option["type"] == "str":  # identifiers: the core's values in capitals
        items = tuple((value.upper(),) + VALUE_LABELS[value] for value in options.offered_values(option))
        return EnumProperty(items=items, default=option["default"].upper(), **keywords)
    if option["type"] == "bool":
        return BoolProperty(default=option["default"], **keywords)
    kind = IntProperty if option["type"] == "int" else FloatProperty
    return kind(default=option["default"], **options.property_limits(option), **keywords)


def automatic_checkbox(name, manual):
    """A checkbox that is on when `name` holds the core's automatic value; unticking it sets `manual`."""
    automatic = _schema[name]["automatic"]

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
        items=label_input.SEGMENTATION_SOURCES, default='FACE_MAPS', **STATIC)
    attribute_name: StringProperty(
        name="Attribute", description="INT face attribute (labels) or BOOLEAN face attribute (a region)",
        **_search(usable_face_attributes), **STATIC)
    vertex_group: StringProperty(name="Group", description="Vertex group used as the initial region", **STATIC)
    colour_source: EnumProperty(
        name="Colours", description="Colours for the colour criterion and for colour regions",
        items=colour_input.COLOUR_SOURCES, default='NONE', **STATIC)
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
        "applied)", items=mesh_input.MESH_SOURCES, default='EVALUATED', **STATIC)
    criterion: option_property("criterion", "Criterion", "What the boundaries are attracted to")
    scheme: option_property("scheme", "Scheme", "Time stepping of the flow")
    band_rings: option_property("band_rings", "Band", "Width of the narrow band around the curves, in rings of faces",
                                soft_max=20)
    reinit_interval: option_property("reinit_interval", "Reinit",
                                     "Steps between reinitialisations of the distance functions", soft_max=100)
    max_steps: option_property("max_steps", "Max Steps", "Hard cap on the number of flow steps; -1 = automatic, a "
                               "safety net that runs end before (they stop when the boundaries settle); 0 = no flow",
                               soft_max=10000)
    max_steps_automatic: automatic_checkbox("max_steps", 1000)
    gamma: option_property("gamma", "Gamma", "Concavity sensitivity (Eq. 5); 0 = automatic, scale-free",
                           soft_max=100.0)
    gamma_automatic: automatic_checkbox("gamma", 1.0)
    balloon: option_property("balloon", "Balloon", "Balloon force nu: positive grows the segments into the unlabelled "
                             "rest, negative shrinks them (Figs. 7-8); a region grows only where its boundary bends "
                             "less than nu (a disc of radius r, in world units, needs more than 1/r)",
                             soft_min=-10.0, soft_max=10.0)
    keep_segments: option_property("keep_segments", "Keep Segments", "Never let a segment vanish")
    vanishing_depth: option_property("vanishing_depth", "Min Depth", "A segment no deeper than this fraction of "
                                     "the square root of the surface area (or 3 edges, the larger) may vanish; deeper "
                                     "ones keep a core", soft_max=0.3, precision=3, step=1)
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
                 "image") + options.PANEL_OPTIONS + ("curve_thickness", "live_preview", "auto_segments",
                                                     "auto_smoothing", "region_curve", "mesh_source")


def default_settings():
    """The PropertyGroup's defaults as a plain dict (for scripts that do not touch the scene)."""
    properties = SegrefineSettings.__annotations__  # deferred properties: readable before registration
    return {name: properties[name].keywords.get("default", None if properties[name].function is PointerProperty
                                                 else "") for name in SETTING_NAMES}


def settings_dict(settings):
    """scene.segrefine as a plain dict: the operator, the CLI and tests all pass such a dict."""
    return {name: getattr(settings, name) for name in SETTING_NAMES}


def refine_options(settings):
    """The core's keyword options from a settings dict (checked; enum identifiers become the core's spellings)."""
    return options.validate_options({name: settings[name] for name in options.PANEL_OPTIONS})


classes = (SegrefineSettings,)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.segrefine = PointerProperty(type=SegrefineSettings)


def unregister():
    del bpy.types.Scene.segrefine
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
