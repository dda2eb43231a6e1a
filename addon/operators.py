# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators: `segrefine.refine` and `segrefine.auto_segment` (both modal in the UI, the core's work in a thread;
synchronous in background mode) and `segrefine.select_problems`.

Operator -> settings dict -> plain functions (`prepare`, `refine_objects`, `write_all`): the same path serves the
panel, `bpy.ops.segrefine.refine()` from scripts and cli.py. Outputs are written only after every object's run has
succeeded, so an error or a cancel leaves the scene exactly as it was.
"""
import threading
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, StringProperty

from . import blender_io, mesh_check, native, pipeline, properties, results

# What the running modal operator shows; read by the panel and the UI test.
modal_state = {"running": False, "object": "", "fraction": 0.0, "preview_updates": 0, "preview_points": 0,
               "draws": 0}


class Job:
    """One object's inputs, ready for the core (built in the main thread: bpy is not thread-safe).

    `mesh` is the mesh read (settings["mesh_source"]: evaluated or base; object space, Blender's indices); the core
    refines it in the world-space metric (mesh_check.metric_matrix) without its loose vertices, and `result` comes
    back in `mesh`'s terms (object-space curves, a label for every vertex)."""

    def __init__(self, obj, settings):
        self.object = obj
        self.name = obj.name
        mesh_source = settings.get("mesh_source", 'EVALUATED')
        with blender_io.readable_mesh(obj, mesh_source) as mesh:
            self.mesh = blender_io.read_mesh(obj, mesh, mesh_source)
            colours = blender_io.read_colours(obj, self.mesh, settings["colour_source"],
                                              settings["colour_attribute"], settings["image"], mesh)
            self.polygon_labels = blender_io.read_face_labels(
                obj, settings["segmentation_source"], settings["attribute_name"], settings["vertex_group"],
                settings["colour_source"], settings["colour_attribute"], settings["image"],
                settings.get("region_curve"), mesh, self.mesh)
        self.vertex_colours = colours.get("vertex_colours") if colours else None
        self.corner_colours = colours.get("corner_colours") if colours else None
        self.names = blender_io.segment_names(obj, settings["segmentation_source"], settings["vertex_group"],
                                              settings.get("region_curve"))
        self.core_mesh = mesh_check.CoreMesh(self.mesh, mesh_check.metric_matrix(obj.matrix_world))
        self.options = properties.refine_options(settings)
        self.thickness = settings["curve_thickness"]
        self.result = None
        self.summary = None

    def run(self, progress=None):
        core = self.core_mesh
        if progress is not None:
            user_progress = progress

            def progress(fraction, curves):  # the preview draws object-space curves
                return user_progress(fraction, core.object_curves(curves))
        try:
            result = pipeline.refine_mesh(core.mesh, self.polygon_labels, self.options,
                                          core.vertex_values(self.vertex_colours), self.corner_colours, progress)
        except ValueError as error:
            raise type(error)(core.core_message(str(error))) from error
        self.result = core.object_result(result)
        self.summary = results.summarise(self.result.report, self.polygon_labels, self.result.polygon_labels,
                                         self.names, blender_io.mesh_description(self.mesh),
                                         self.options["keep_segments"])
        return self.result

    def line(self):
        """The result line: how the run ended, what changed, what it took and which mesh it refined."""
        return results.line(self.name, self.summary)


def target_objects(context, names=""):
    """The mesh objects to refine, chosen as Blender's own operators choose them: the selected mesh objects (in Edit
    Mode those being edited), the active one first, whatever the type of the active object; the active mesh alone
    when no mesh is selected. `names` (comma-separated, from scripts) names them instead."""
    if names:
        objects = []
        for name in (part.strip() for part in names.split(",")):
            obj = bpy.data.objects.get(name)
            if obj is None:
                raise blender_io.InputError("no object named %r" % name)
            if obj.type != 'MESH':
                raise blender_io.InputError("%r is a %s, not a mesh" % (obj.name, obj.type.lower()))
            objects.append(obj)
        return objects
    in_mode = context.objects_in_mode if context.mode == 'EDIT_MESH' else context.selected_objects
    objects = [obj for obj in in_mode if obj.type == 'MESH']
    active = context.active_object
    if active in objects:
        objects.remove(active)
        objects.insert(0, active)
    elif not objects and active is not None and active.type == 'MESH':
        objects = [active]
    return objects


def required_objects(context, names=""):
    """target_objects, or InputError when there is none."""
    objects = target_objects(context, names)
    if not objects:
        raise blender_io.InputError("no mesh object to refine: select one")
    return objects


def prepare(objects, settings):
    """Jobs for `objects`; raises InputError/ValueError naming the object whose input is wrong."""
    jobs = []
    for obj in objects:
        try:
            jobs.append(Job(obj, settings))
        except ValueError as error:
            raise type(error)("%s: %s" % (obj.name, error)) from error
    return jobs


def printing_progress(name):
    """A progress callback that prints a line every 10 % (background mode)."""
    last = [-1]

    def progress(fraction, curves):
        tenth = int(fraction * 10)
        if tenth != last[0]:
            last[0] = tenth
            print("segrefine: %s %3d%% (%d curves)" % (name, int(fraction * 100), len(curves)), flush=True)
        return True
    return progress


def refine_objects(jobs, progress_factory=printing_progress):
    """Run every job synchronously. Raises on the first failure (no outputs written)."""
    for job in jobs:
        try:
            job.run(progress_factory(job.name) if progress_factory else None)
        except ValueError as error:
            raise ValueError("%s: %s" % (job.name, error)) from error
    return jobs


def write_all(context, jobs):
    """Write every job's outputs (switching out of edit mode while writing, as mesh data is only ours there)."""
    for job in jobs:
        blender_io.check_writable(job.object, job.mesh, job.result)
    in_edit_mode = context.mode == 'EDIT_MESH'
    if in_edit_mode:
        bpy.ops.object.mode_set(mode='OBJECT')
    try:
        for job in jobs:
            blender_io.write_outputs(job.object, job.mesh, job.result, job.thickness, job.summary)
    finally:
        if in_edit_mode:
            bpy.ops.object.mode_set(mode='EDIT')


def run_synchronously(context, objects, settings):
    """The whole run, for scripts and background mode: returns the jobs (with results and reports)."""
    jobs = prepare(objects, settings)
    refine_objects(jobs)
    write_all(context, jobs)
    for job in jobs:
        print(job.line(), flush=True)
    return jobs


def result_messages(jobs):
    """The operator's reports after a run: the result line, then each object's warnings."""
    level = results.report_level([job.summary for job in jobs])
    messages = [(level, "; ".join(job.line() for job in jobs))]
    messages += [('WARNING', "segrefine: %s: %s" % (job.name, warning)) for job in jobs
                 for warning in job.summary["warnings"]]
    return messages


def _message(error):
    text = str(error)
    return text if text.startswith("segrefine") else "segrefine: " + text


def _expected_errors():
    return (ValueError, native.NativeModuleError, RuntimeError)


class SEGREFINE_OT_refine(bpy.types.Operator):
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
        if not target_objects(context):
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
            objects = required_objects(context, self.objects)
            jobs = run_synchronously(context, objects, settings)
        except native.cancelled_exception():
            self.report({'WARNING'}, "segrefine: cancelled")
            return {'CANCELLED'}
        except _expected_errors() as error:
            self.report({'ERROR'}, _message(error))
            return {'CANCELLED'}
        for level, text in result_messages(jobs):
            self.report({level}, text)
        return {'FINISHED'}

    def invoke(self, context, event):
        if bpy.app.background or self.synchronous:
            return self.execute(context)
        settings = self.settings(context)
        try:
            objects = required_objects(context, self.objects)
            self._jobs = prepare(objects, settings)
            native.require("refine")
        except _expected_errors() as error:
            self.report({'ERROR'}, _message(error))
            return {'CANCELLED'}
        self._preview = settings["live_preview"]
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

    # The worker thread touches no bpy data: numpy in, numpy out, state behind a lock.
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
            return self._finish(context, {'CANCELLED'}, ('ERROR', _message(error)))
        self._index += 1
        if self._index < len(self._jobs):
            self._start_job()
            return {'RUNNING_MODAL'}
        try:
            write_all(context, self._jobs)
        except _expected_errors() as error:
            return self._finish(context, {'CANCELLED'}, ('ERROR', _message(error)))
        return self._finish(context, {'FINISHED'}, *result_messages(self._jobs))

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
        matrix = np.array(obj.matrix_world)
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
        coords = np.concatenate(segments).astype(np.float32) if segments else np.zeros((0, 3), np.float32)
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
        self._shader.uniform_float("color", (*blender_io.PREVIEW_COLOUR, 1.0))
        self._batch.draw(self._shader)
        gpu.state.depth_test_set('NONE')
        gpu.state.line_width_set(1.0)
        modal_state["draws"] += 1


def tag_redraw(context):
    """Redraw the 3D viewports (the panel and the preview)."""
    screen = context.window.screen if context.window else None
    for area in (screen.areas if screen else ()):
        if area.type == 'VIEW_3D':
            area.tag_redraw()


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


# What the running Auto-segment shows; read by the panel and the UI test.
auto_state = {"running": False, "object": "", "started": 0.0}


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
        except _expected_errors() as error:
            self.report({'ERROR'}, _message(error))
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
        except _expected_errors() as error:
            self.report({'ERROR'}, _message(error))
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
            return self._stop(context, {'CANCELLED'}, 'ERROR', _message(self._outcome["error"]))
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


INITIAL_ATTRIBUTE = "segrefine_initial"


def sdf_input(obj):
    """obj's base mesh for the SDF segmentation: InputError unless it is closed (the core's SDF needs that)."""
    mesh_arrays = blender_io.read_mesh(obj)
    edges = np.sort(mesh_arrays.F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    if (uses == 1).any():
        raise blender_io.InputError(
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


class SEGREFINE_OT_select_problems(bpy.types.Operator):
    bl_idname = "segrefine.select_problems"
    bl_label = "Select Problems"
    bl_description = ("Select the polygons, edges and vertices that keep the active mesh from being refined (zero-area "
                      "polygons, edges of more than two faces, vertices where separate fans meet) and enter Edit Mode")
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return poll_active_mesh(cls, context, ('OBJECT', 'EDIT_MESH'))

    def execute(self, context):
        obj = context.active_object
        source = context.scene.segrefine.mesh_source
        try:
            error, _ = blender_io.mesh_problem(obj, source)
        except _expected_errors() as failure:
            self.report({'ERROR'}, _message(failure))
            return {'CANCELLED'}
        if error is None:
            self.report({'INFO'}, "segrefine: %s has nothing that keeps it from being refined" % obj.name)
            return {'FINISHED'}
        if not error.base_topology:
            self.report({'WARNING'}, "segrefine: %s: %s; these are elements of the evaluated mesh, which cannot be "
                                     "selected: apply the modifiers, or set Mesh to Base Mesh" % (obj.name, error))
            return {'CANCELLED'}
        blender_io.select_elements(obj, error.polygons, error.edges, error.vertices)
        self.report({'WARNING'}, "segrefine: %s: selected %d polygons, %d edges, %d vertices: %s"
                    % (obj.name, len(error.polygons), len(error.edges), len(error.vertices), error))
        return {'FINISHED'}


classes = (SEGREFINE_OT_refine, SEGREFINE_OT_auto_segment, SEGREFINE_OT_select_problems)

register, unregister = bpy.utils.register_classes_factory(classes)
