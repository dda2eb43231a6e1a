# SPDX-License-Identifier: GPL-3.0-or-later
"""The modal run of `segrefine.refine` in the UI: each object's core run in a worker thread, progress and the live
preview from a timer, Esc to cancel.

The worker thread touches no bpy data: numpy in, numpy out, state behind a lock. Outputs are written in the main
thread once every object's run has succeeded (jobs.write_all).
"""
import threading
import time

import bpy
import numpy as np

from . import jobs, native
from .operator_utils import error_message, expected_errors, tag_redraw
from .outputs import PREVIEW_COLOUR

# What the running modal operator shows; read by the panel and the UI test.
modal_state = {"running": False, "object": "", "fraction": 0.0, "preview_updates": 0, "preview_points": 0,
               "draws": 0}


def preview_lines(curves, matrix):
    """Line-segment end points (k, 3) float32 of `curves` (object space, point lists or curve dicts) in the world
    space of `matrix` (4 x 4)."""
    segments = []
    for curve in curves:
        points = np.asarray(curve["points"] if isinstance(curve, dict) else curve, dtype=np.float64)
        if len(points) < 2:
            continue
        points = points @ matrix[:3, :3].T + matrix[:3, 3]
        closed = bool(curve.get("closed", False)) if isinstance(curve, dict) else False
        ends = np.vstack([points[1:], points[:1]]) if closed else points[1:]
        starts = points[:len(ends)]
        segments.append(np.stack([starts, ends], axis=1).reshape(-1, 3))
    return np.concatenate(segments).astype(np.float32) if segments else np.zeros((0, 3), np.float32)


class RefineModal:
    """The modal half of the Refine operator (a mixin of SEGREFINE_OT_refine): `run_modal` starts it."""

    def run_modal(self, context, refine_jobs, preview):
        """Run `refine_jobs` (jobs.prepare) one after the other, drawing the latest curves when `preview`."""
        self._jobs = refine_jobs
        self._preview = preview
        self._index = 0
        self._cancel = False
        self._cancel_time = None
        self._lock = threading.Lock()
        self._batch = None
        self._drawn_updates = -1
        modal_state.update(running=True, fraction=0.0, preview_updates=0, preview_points=0, draws=0)
        self._start_job()
        window_manager = context.window_manager
        window_manager.progress_begin(0, 100)
        self._timer = window_manager.event_timer_add(0.1, window=context.window)
        self._draw_handle = bpy.types.SpaceView3D.draw_handler_add(self._draw_preview, (), 'WINDOW', 'POST_VIEW')
        window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _start_job(self):
        job = self._jobs[self._index]
        self._latest = {"fraction": 0.0, "curves": None, "updates": 0, "done": False, "error": None}
        modal_state["object"] = job.name

        def progress(fraction, curves):
            with self._lock:
                self._latest["fraction"] = float(fraction)
                self._latest["curves"] = curves
                self._latest["updates"] += 1
            return not self._cancel

        def work():
            try:
                job.run(progress)
            except BaseException as error:  # reported by the modal handler in the main thread
                self._latest["error"] = error
            self._latest["done"] = True

        self._thread = threading.Thread(target=work, name="segrefine-" + job.name, daemon=True)
        self._thread.start()

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self._cancel = True
            self._cancel_time = time.monotonic()
            return {'RUNNING_MODAL'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        with self._lock:
            fraction = self._latest["fraction"]
            updates = self._latest["updates"]
            curves = self._latest["curves"]
        overall = (self._index + fraction) / len(self._jobs)
        modal_state["fraction"] = overall
        context.window_manager.progress_update(int(100 * overall))
        if self._preview and updates != self._drawn_updates and curves is not None:
            self._drawn_updates = updates
            self._update_preview(self._jobs[self._index].object, curves)
        tag_redraw(context)
        if self._cancel and not self._latest["done"]:
            # The core checks the callback every step; give up waiting after 5 s (its result is dropped).
            if time.monotonic() - self._cancel_time > 5.0:
                return self._finish(context, {'CANCELLED'}, ('WARNING', "segrefine: cancelled"))
            return {'RUNNING_MODAL'}
        if not self._latest["done"]:
            return {'RUNNING_MODAL'}
        error = self._latest["error"]
        if self._cancel or isinstance(error, native.cancelled_exception()):
            return self._finish(context, {'CANCELLED'}, ('WARNING', "segrefine: cancelled"))
        if error is not None:
            return self._finish(context, {'CANCELLED'}, ('ERROR', error_message(error)))
        self._index += 1
        if self._index < len(self._jobs):
            self._start_job()
            return {'RUNNING_MODAL'}
        try:
            jobs.write_all(context, self._jobs)
        except expected_errors() as error:
            return self._finish(context, {'CANCELLED'}, ('ERROR', error_message(error)))
        return self._finish(context, {'FINISHED'}, *jobs.result_messages(self._jobs))

    def _finish(self, context, status, *messages):
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        bpy.types.SpaceView3D.draw_handler_remove(self._draw_handle, 'WINDOW')
        self._batch = None
        modal_state["running"] = False
        tag_redraw(context)
        for level, text in messages:
            self.report({level}, text)
            print(text, flush=True)
        return status

    def cancel(self, context):  # Blender ends the operator (window closed, file loaded)
        self._cancel = True
        self._finish(context, {'CANCELLED'}, ('WARNING', "segrefine: cancelled"))

    def _update_preview(self, obj, curves):
        """A line batch of the latest curves in world space (no scene data is touched while running)."""
        import gpu
        from gpu_extras.batch import batch_for_shader
        coords = preview_lines(curves, np.array(obj.matrix_world))
        try:
            shader = gpu.shader.from_builtin('UNIFORM_COLOR')
        except ValueError:
            shader = gpu.shader.from_builtin('3D_UNIFORM_COLOR')
        self._shader = shader
        self._batch = batch_for_shader(shader, 'LINES', {"pos": coords.tolist()})
        modal_state["preview_updates"] += 1
        modal_state["preview_points"] = len(coords)

    def _draw_preview(self):
        if self._batch is None:
            return
        import gpu
        gpu.state.line_width_set(3.0)
        gpu.state.depth_test_set('LESS_EQUAL')
        self._shader.bind()
        self._shader.uniform_float("color", (*PREVIEW_COLOUR, 1.0))
        self._batch.draw(self._shader)
        gpu.state.depth_test_set('NONE')
        gpu.state.line_width_set(1.0)
        modal_state["draws"] += 1
