# SPDX-License-Identifier: GPL-3.0-or-later
"""What every segrefine operator does the same way: poll on the active mesh, report an error, redraw the viewports.

No bpy import: these work on the context and the errors they are given.
"""
from . import native


def poll_active_mesh(cls, context, modes):
    """An operator's poll: the active object is a mesh and the context mode one of `modes`."""
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        cls.poll_message_set("Select a mesh object")
        return False
    if context.mode not in modes:
        cls.poll_message_set("Switch to Object Mode" if modes == ('OBJECT',) else "Switch to Object or Edit Mode")
        return False
    return True


def expected_errors():
    """What a run raises on bad input or a missing core: reported, not raised."""
    return (ValueError, native.NativeModuleError, RuntimeError)


def error_message(error):
    text = str(error)
    return text if text.startswith("segrefine") else "segrefine: " + text


def tag_redraw(context):
    """Redraw the 3D viewports (the panel and the preview)."""
    screen = context.window.screen if context.window else None
    for area in (screen.areas if screen else ()):
        if area.type == 'VIEW_3D':
            area.tag_redraw()
