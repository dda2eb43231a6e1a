# SPDX-License-Identifier: GPL-3.0-or-later
"""`segrefine.auto_segment`: an initial segmentation of a closed mesh by the core's CGAL shape diameter function,
written to the INT face attribute 'segrefine_initial' and made the Source to refine. Modal in the UI (the core's
call in a thread), synchronous in background mode and from cli.py (`auto_segment`).
"""
import threading
import time

import bpy
import numpy as np

from . import native, pipeline
from .mesh_input import InputError, read_mesh
from .operator_utils import error_message, expected_errors, poll_active_mesh, tag_redraw

INITIAL_ATTRIBUTE = "segrefine_initial"
# What the running Auto-segment shows; read by the panel and the UI test.
auto_state = {"running": False, "object": "", "started": 0.0}


def sdf_input(obj):
    """obj's base mesh for the SDF segmentation: InputError unless it is closed (the core's SDF needs that)."""
    mesh_arrays = read_mesh(obj)
    edges = np.sort(mesh_arrays.F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    if (uses == 1).any():
        raise InputError(
            "Auto-segment needs a closed mesh; %r has %d boundary edges: close them (Mesh > Clean Up > Fill Holes) "
            "or choose a Source drawn by hand" % (obj.name, int((uses == 1).sum())))
    return mesh_arrays


def write_sdf_labels(obj, mesh_arrays, triangle_labels):
    """Per-polygon SDF labels from per-triangle ones, into obj's INT face attribute 'segrefine_initial' (replacing
    an older one)."""
    labels = pipeline.polygon_labels_from_triangles(np.asarray(triangle_labels, dtype=np.int32),
                                                    mesh_arrays.triangle_polygons,
                                                    pipeline.triangle_areas(mesh_arrays.V, mesh_arrays.F),
                                                    mesh_arrays.polygon_count)
    mesh = obj.data
    old = mesh.attributes.get(INITIAL_ATTRIBUTE)
    if old is not None:
        mesh.attributes.remove(old)
    attribute = mesh.attributes.new(INITIAL_ATTRIBUTE, 'INT', 'FACE')
    attribute.data.foreach_set("value", labels)
    mesh.update()
    return labels


def auto_segment(obj, clusters=5, smoothing=0.26):
    """Write CGAL SDF labels of `obj` into its INT face attribute 'segrefine_initial' (synchronously)."""
    segment_sdf = native.require("segment_sdf")
    mesh_arrays = sdf_input(obj)
    return write_sdf_labels(obj, mesh_arrays, segment_sdf(mesh_arrays.V, mesh_arrays.F, clusters=clusters,
                                                          smoothing=smoothing))


class SEGREFINE_OT_auto_segment(bpy.types.Operator):
    bl_idname = "segrefine.auto_segment"
    bl_label = "Auto-segment"
    bl_description = ("Segment the active closed mesh automatically (CGAL shape diameter function) into the INT face "
                      "attribute 'segrefine_initial', and make it the Source to refine. Esc cancels")
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        if auto_state["running"]:
            cls.poll_message_set("Auto-segment is already running (Esc cancels it)")
            return False
        return poll_active_mesh(cls, context, ('OBJECT',))

    def execute(self, context):
        settings = context.scene.segrefine
        obj = context.active_object
        try:
            labels = auto_segment(obj, settings.auto_segments, settings.auto_smoothing)
        except expected_errors() as error:
            self.report({'ERROR'}, error_message(error))
            return {'CANCELLED'}
        return self._done(context, obj, labels)

    def invoke(self, context, event):
        """The SDF segmentation is one blocking call of the core (it releases the GIL): it runs in a thread, a timer
        polls it, Esc stops waiting for it and leaves the scene as it was (its result is dropped)."""
        if bpy.app.background:
            return self.execute(context)
        settings = context.scene.segrefine
        self._object = context.active_object
        try:
            self._mesh = sdf_input(self._object)
            segment_sdf = native.require("segment_sdf")
        except expected_errors() as error:
            self.report({'ERROR'}, error_message(error))
            return {'CANCELLED'}
        # The thread sees only these locals: a cancelled operator is freed while the call still runs.
        outcome = self._outcome = {}
        clusters, smoothing = settings.auto_segments, settings.auto_smoothing
        V, F = self._mesh.V, self._mesh.F

        def work():
            try:
                outcome["labels"] = segment_sdf(V, F, clusters=clusters, smoothing=smoothing)
            except BaseException as error:  # reported by the modal handler in the main thread
                outcome["error"] = error
        threading.Thread(target=work, name="segrefine-sdf", daemon=True).start()
        auto_state.update(running=True, object=self._object.name, started=time.monotonic())
        self._timer = context.window_manager.event_timer_add(0.1, window=context.window)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            return self._stop(context, {'CANCELLED'}, 'WARNING', "segrefine: Auto-segment cancelled")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        tag_redraw(context)
        if "error" in self._outcome:
            return self._stop(context, {'CANCELLED'}, 'ERROR', error_message(self._outcome["error"]))
        if "labels" not in self._outcome:
            return {'RUNNING_MODAL'}
        self._stop(context, {'FINISHED'})
        return self._done(context, self._object, write_sdf_labels(self._object, self._mesh, self._outcome["labels"]))

    def _stop(self, context, status, level=None, message=None):
        context.window_manager.event_timer_remove(self._timer)
        auto_state["running"] = False
        tag_redraw(context)
        if message:
            self.report({level}, message)
        return status

    def _done(self, context, obj, labels):
        settings = context.scene.segrefine
        settings.segmentation_source = 'ATTRIBUTE'
        settings.attribute_name = INITIAL_ATTRIBUTE
        self.report({'INFO'}, "segrefine: %s segmented into %d segments in the attribute %r, now the Source"
                    % (obj.name, len(np.unique(labels)), INITIAL_ATTRIBUTE))
        return {'FINISHED'}
