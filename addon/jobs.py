# SPDX-License-Identifier: GPL-3.0-or-later
"""A run as plain functions: operator -> settings dict -> `prepare`, `refine_objects`, `write_all`.

The same path serves the panel, `bpy.ops.segrefine.refine()` from scripts, cut.py and cli.py. Outputs are written
only after every object's run has succeeded, so an error or a cancel leaves the scene exactly as it was.
"""
import bpy

from . import mesh_check, pipeline, properties, results
from .colour_input import read_colours
from .label_input import read_face_labels, segment_names
from .mesh_input import InputError, mesh_description, read_mesh, readable_mesh
from .outputs import check_writable, write_outputs


class Job:
    """One object's inputs, ready for the core (built in the main thread: bpy is not thread-safe).

    `mesh` is the mesh read (settings["mesh_source"]: evaluated or base; object space, Blender's indices); the core
    refines it in the world-space metric (mesh_check.metric_matrix) without its loose vertices, and `result` comes
    back in `mesh`'s terms (object-space curves, a label for every vertex)."""

    def __init__(self, obj, settings):
        self.object = obj
        self.name = obj.name
        mesh_source = settings.get("mesh_source", 'EVALUATED')
        with readable_mesh(obj, mesh_source) as mesh:
            self.mesh = read_mesh(obj, mesh, mesh_source)
            colours = read_colours(obj, self.mesh, settings["colour_source"], settings["colour_attribute"],
                                   settings["image"], mesh)
            self.polygon_labels = read_face_labels(
                obj, settings["segmentation_source"], settings["attribute_name"], settings["vertex_group"],
                settings["colour_source"], settings["colour_attribute"], settings["image"],
                settings.get("region_curve"), mesh, self.mesh)
        self.vertex_colours = colours.get("vertex_colours") if colours else None
        self.corner_colours = colours.get("corner_colours") if colours else None
        self.names = segment_names(obj, settings["segmentation_source"], settings["vertex_group"],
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
                                         self.names, mesh_description(self.mesh),
                                         self.options["keep_segments"], self.options["balloon"], len(core.mesh.F))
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
                raise InputError("no object named %r" % name)
            if obj.type != 'MESH':
                raise InputError("%r is a %s, not a mesh" % (obj.name, obj.type.lower()))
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
        raise InputError("no mesh object to refine: select one")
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
        check_writable(job.object, job.mesh, job.result)
    in_edit_mode = context.mode == 'EDIT_MESH'
    if in_edit_mode:
        bpy.ops.object.mode_set(mode='OBJECT')
    try:
        for job in jobs:
            write_outputs(job.object, job.mesh, job.result, job.thickness, job.summary)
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
