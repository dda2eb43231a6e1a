# SPDX-License-Identifier: GPL-3.0-or-later
"""Colours of a Blender mesh object for the colour criterion and colour regions (COLOUR_SOURCES): a colour attribute
or an image texture sampled through the active UV map, as sRGB 0-1.
"""
import numpy as np

from . import pipeline
from .mesh_input import InputError, get_array, readable_mesh

COLOUR_SOURCES = (
    ("NONE", "None", "No colours"),
    ("ATTRIBUTE", "Attribute", "A colour attribute (point or face corner, byte or float)"),
    ("IMAGE", "Image", "An image texture sampled through the active UV map"),
)


def face_colours_from(obj, colours, mesh=None):
    """Mean sRGB colour of each polygon of `mesh` (default: obj.data) from read_colours' result."""
    mesh = obj.data if mesh is None else mesh
    count = len(mesh.polygons)
    starts = get_array(mesh.polygons, "loop_start", np.int32, count)
    if "vertex_colours" in colours:
        loop_vertices = get_array(mesh.loops, "vertex_index", np.int32, len(mesh.loops))
        per_loop = colours["vertex_colours"][loop_vertices]
    else:
        per_loop = colours["loop_colours"]
    totals = np.diff(np.append(starts, len(mesh.loops)))
    return np.add.reduceat(per_loop, starts, axis=0) / totals[:, None]


def read_colours(obj, mesh_arrays, source, attribute_name="", image=None, mesh=None):
    """Colours for the core, sRGB 0-1: {"vertex_colours": (n, 3)} or {"corner_colours": (m, 3, 3), "loop_colours":
    (loops, 3)}; None when `source` is 'NONE'. Blender's colour attributes are scene-linear (byte ones are stored as
    sRGB bytes but read back linear), so both kinds go through the sRGB transfer function. Read from `mesh` (see
    readable_mesh; default: the base mesh, Edit Mode's state included), which `mesh_arrays` was read from."""
    if source == 'NONE':
        return None
    if mesh is None:
        with readable_mesh(obj) as mesh:
            return read_colours(obj, mesh_arrays, source, attribute_name, image, mesh)
    if source == 'ATTRIBUTE':
        attribute = mesh.attributes.get(attribute_name) if attribute_name else None
        if attribute is None:
            raise InputError("mesh %r has no colour attribute %r" % (mesh.name, attribute_name))
        if attribute.data_type not in ('FLOAT_COLOR', 'BYTE_COLOR'):
            raise InputError("attribute %r is %s, not a colour attribute" % (attribute_name, attribute.data_type))
        if attribute.domain == 'POINT':
            linear = get_array(attribute.data, "color", np.float32, len(mesh.vertices), 4)
            return {"vertex_colours": pipeline.srgb_from_linear(linear[:, :3])}
        if attribute.domain == 'CORNER':
            linear = get_array(attribute.data, "color", np.float32, len(mesh.loops), 4)
            loop_colours = pipeline.srgb_from_linear(linear[:, :3])
            return {"corner_colours": loop_colours[mesh_arrays.triangle_loops], "loop_colours": loop_colours}
        raise InputError("colour attribute %r is on the %s domain; use a point or face corner one"
                         % (attribute_name, attribute.domain))
    if source == 'IMAGE':
        if image is None:
            raise InputError("choose an image texture")
        uv_layer = mesh.uv_layers.active
        if uv_layer is None:
            raise InputError("mesh %r has no UV map to sample image %r through" % (mesh.name, image.name))
        width, height = image.size
        if width == 0 or height == 0:
            raise InputError("image %r has no pixels (missing file?)" % image.name)
        channels = image.channels
        pixels = np.empty(width * height * channels, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        pixels = pixels.reshape(height, width, channels)
        uv = get_array(uv_layer.data, "uv", np.float32, len(mesh.loops), 2)
        samples = pipeline.sample_image(pixels[:, :, :3] if channels >= 3 else np.repeat(pixels[:, :, :1], 3, 2), uv)
        # Byte images hold their colour space's encoded values; float images are scene-linear.
        colour_space = image.colorspace_settings.name
        if image.is_float or colour_space in ("Linear", "Linear Rec.709", "Linear CIE-XYZ D65", "scene_linear"):
            samples = pipeline.srgb_from_linear(samples)
        loop_colours = np.clip(samples, 0.0, 1.0)
        return {"corner_colours": loop_colours[mesh_arrays.triangle_loops], "loop_colours": loop_colours}
    raise InputError("unknown colour source %r" % source)

