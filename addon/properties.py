# SPDX-License-Identifier: GPL-3.0-or-later
"""All settings in one PropertyGroup on the Scene: `scene.segrefine`."""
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


class SegrefineSettings(bpy.types.PropertyGroup):
    segmentation_source: EnumProperty(
        name="Segmentation", description="Where the initial segmentation comes from",
        items=blender_io.SEGMENTATION_SOURCES, default='FACE_MAPS')
    attribute_name: StringProperty(
        name="Attribute", description="INT face attribute (labels) or BOOLEAN face attribute (a region)")
    vertex_group: StringProperty(name="Vertex Group", description="Vertex group used as the initial region")
    colour_source: EnumProperty(
        name="Colours", description="Colours for the colour criterion and for colour regions",
        items=blender_io.COLOUR_SOURCES, default='NONE')
    colour_attribute: StringProperty(name="Colour Attribute", description="Colour attribute (point or face corner)")
    image: PointerProperty(name="Image", type=bpy.types.Image,
                           description="Image texture sampled through the active UV map")
    region_curve: PointerProperty(
        name="Curve", type=bpy.types.Object, poll=lambda self, obj: obj.type == 'CURVE',
        description="A closed curve drawn on the surface; the region it encloses (the smaller side) is the initial "
                    "region, the rest unlabelled (use the balloon to grow or shrink it)")
    mesh_source: EnumProperty(
        name="Mesh", description="Which mesh to refine: the evaluated one (modifiers applied, what the viewport "
        "shows) or the object's base mesh. Either way lengths are measured in world space (the object's scale "
        "applied)", items=blender_io.MESH_SOURCES, default='EVALUATED')
    criterion: EnumProperty(name="Criterion", description="What the boundaries are attracted to",
                            items=CRITERIA, default=_defaults["criterion"].upper())
    scheme: EnumProperty(name="Scheme", description="Time stepping of the flow", items=SCHEMES,
                         default=_defaults["scheme"].upper())
    band_rings: IntProperty(name="Band Rings", description="Width of the narrow band around the curves, in rings",
                            default=_defaults["band_rings"], **_limits["band_rings"], soft_max=20)
    reinit_interval: IntProperty(name="Reinitialise Every",
                                 description="Steps between reinitialisations of the distance functions",
                                 default=_defaults["reinit_interval"], **_limits["reinit_interval"],
                                 soft_max=100)
    max_steps: IntProperty(name="Max Steps",
                           description="Hard cap on the number of flow steps; -1 = automatic, a safety net that runs "
                                       "end before (they stop when the boundaries settle); 0 = no flow",
                           default=_defaults["max_steps"], **_limits["max_steps"], soft_max=10000)
    gamma: FloatProperty(name="Gamma", description="Concavity sensitivity (Eq. 5); 0 = automatic, scale-free",
                         default=_defaults["gamma"], min=0.0, soft_max=100.0)
    balloon: FloatProperty(name="Balloon", description="Balloon force nu: positive grows the segments, negative "
                           "shrinks them (Figs. 7-8)", default=_defaults["balloon"], soft_min=-1.0, soft_max=1.0)
    keep_segments: BoolProperty(name="Keep Segments", description="Never let a segment vanish",
                                default=_defaults["keep_segments"])
    all_selected: BoolProperty(name="All Selected", description="Refine every selected mesh object, not only the "
                               "active one", default=False)
    curve_thickness: FloatProperty(name="Curve Thickness", description="Bevel radius of the output curves, as a "
                                   "fraction of the mean edge length", default=0.15, min=0.0, soft_max=1.0)
    live_preview: BoolProperty(name="Live Preview", description="Draw the curves while the flow runs", default=True)
    auto_segments: IntProperty(name="Segments", description="Number of SDF clusters for Auto-segment", default=5,
                               min=2, max=100)
    auto_smoothing: FloatProperty(name="Smoothing", description="SDF smoothing for Auto-segment", default=0.26,
                                  min=0.0, max=1.0)


SETTING_NAMES = ("segmentation_source", "attribute_name", "vertex_group", "colour_source", "colour_attribute",
                 "image", "criterion", "scheme", "band_rings", "reinit_interval", "max_steps", "gamma", "balloon",
                 "keep_segments", "all_selected", "curve_thickness", "live_preview", "auto_segments",
                 "auto_smoothing", "region_curve", "mesh_source")


def default_settings():
    """The PropertyGroup's defaults as a plain dict (for scripts that do not touch the scene)."""
    return {"segmentation_source": 'FACE_MAPS', "attribute_name": "", "vertex_group": "", "colour_source": 'NONE',
            "colour_attribute": "", "image": None, "criterion": 'CONCAVITY', "scheme": 'EXPLICIT',
            "band_rings": _defaults["band_rings"], "reinit_interval": _defaults["reinit_interval"],
            "max_steps": _defaults["max_steps"], "gamma": _defaults["gamma"], "balloon": _defaults["balloon"],
            "keep_segments": _defaults["keep_segments"], "all_selected": False, "curve_thickness": 0.15,
            "live_preview": True, "auto_segments": 5, "auto_smoothing": 0.26, "region_curve": None,
            "mesh_source": 'EVALUATED'}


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
