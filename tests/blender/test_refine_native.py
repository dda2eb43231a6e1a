# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on with the compiled core's refine(): outputs on the surface, labels, replacement, failures, cancel, the
command-line script. These need _segrefine.refine."""
import json
import os
import subprocess
import sys

import bpy
import numpy as np
import pytest
from helpers import polygon_centres, set_face_int_attribute, snapshot, sphere_object
from test_outputs import move_and_rotate, surface_distance


def wavy_split(obj):
    centres = polygon_centres(obj)
    return (centres[:, 2] > 0.3 * np.sin(3 * np.arctan2(centres[:, 1], centres[:, 0]))).astype(np.int32)


@pytest.fixture
def sphere(scene):
    obj = sphere_object(subdivisions=3)
    set_face_int_attribute(obj, "parts", wavy_split(obj) * 4 + 3)  # label values 3 and 7
    scene.segrefine.segmentation_source = 'ATTRIBUTE'
    scene.segrefine.attribute_name = "parts"
    scene.segrefine.max_steps = 300
    return obj


def run(addon, obj):
    settings = addon.properties.settings_dict(bpy.context.scene.segrefine)
    return addon.jobs.run_synchronously(bpy.context, [obj], settings)[0]


def test_refine_outputs_on_surface_and_follow_transform(addon, sphere):
    job = run(addon, sphere)
    curves, groups, attribute = addon.outputs.find_outputs(sphere)
    assert len(curves) == 1 and len(curves[0].data.splines) == len(job.result.curves) >= 1
    assert all(spline.type == 'POLY' for spline in curves[0].data.splines)
    assert surface_distance(sphere, addon.outputs.world_points(curves[0])).max() < 1e-5
    move_and_rotate(sphere)
    assert surface_distance(sphere, addon.outputs.world_points(curves[0])).max() < 1e-5
    report = job.result.report
    for key in ("steps", "converged", "reason", "curve_count", "curve_length"):
        assert key in report


def test_refine_labels_in_groups_and_attribute(addon, sphere):
    job = run(addon, sphere)
    _, groups, attribute = addon.outputs.find_outputs(sphere)
    values = np.empty(len(sphere.data.polygons), np.int32)
    attribute.data.foreach_get("value", values)
    assert values.tolist() == job.result.polygon_labels.tolist()
    assert set(values.tolist()) <= {3, 7}
    vertex_labels = job.result.vertex_labels
    for group in groups:
        label = int(group.name.split("_")[1])
        members = [v.index for v in sphere.data.vertices if any(e.group == group.index for e in v.groups)]
        assert sorted(members) == np.flatnonzero(vertex_labels == label).tolist()


def test_refine_second_run_replaces_first(addon, sphere):
    bpy.ops.segrefine.refine()
    first = snapshot()
    bpy.ops.segrefine.refine()
    assert snapshot() == first and len(bpy.data.curves) == 1


def test_refine_bad_mesh_reports_and_changes_nothing(addon, sphere):
    bpy.ops.segrefine.refine()
    sphere.data.vertices[5].co = (float("nan"), 0.0, 0.0)
    before = snapshot()
    with pytest.raises(RuntimeError, match="segrefine"):
        bpy.ops.segrefine.refine()
    assert snapshot() == before


def test_refine_cancel_from_progress(addon, sphere):
    native = addon.native.get()
    job = addon.jobs.prepare([sphere], addon.properties.settings_dict(bpy.context.scene.segrefine))[0]
    calls = []

    def progress(fraction, curves):
        calls.append(fraction)
        return False
    with pytest.raises(native.Cancelled):
        job.run(progress)
    assert calls and addon.outputs.find_outputs(sphere) == ([], [], None)


def blender_command(*arguments):
    return [bpy.app.binary_path, "-b", "--factory-startup", "-noaudio", *arguments]


def test_cli_refines_named_object_and_reports(addon, sphere, tmp_path):
    scene_file = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(scene_file))
    cli = os.path.join(os.path.dirname(addon.__file__), "cli.py")
    out_file, report_file = tmp_path / "out.blend", tmp_path / "report.json"
    done = subprocess.run(blender_command(str(scene_file), "--python", cli, "--", "--object", "Sphere", "--source",
                                          "ATTRIBUTE", "--attribute", "parts", "--max-steps", "200", "--save",
                                          str(out_file), "--report", str(report_file)),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Sphere:" in done.stdout
    assert "Sphere" in json.loads(report_file.read_text())
    bpy.ops.wm.open_mainfile(filepath=str(out_file))
    assert "Sphere_segrefine" in bpy.data.objects
    assert "segrefine_labels" in bpy.data.objects["Sphere"].data.attributes
    bad = subprocess.run(blender_command(str(scene_file), "--python", cli, "--", "--object", "Nope", "--report",
                                         str(report_file)),
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "no object named 'Nope'" in bad.stderr


def test_auto_segment_then_refine(addon, scene):
    sphere = sphere_object(subdivisions=3)
    sphere.scale = (1.0, 1.0, 3.0)  # an elongated shape for the SDF
    bpy.ops.object.transform_apply(scale=True)
    assert bpy.ops.segrefine.auto_segment() == {'FINISHED'}
    assert "segrefine_initial" in sphere.data.attributes
    assert sys.version_info[:2] == tuple(int(x) for x in addon.native.get().python_version.split(".")[:2])


def test_result_message_warns_at_the_step_cap_and_names_vanished_segments(addon, sphere):
    scene = bpy.context.scene.segrefine
    scene.max_steps = 40  # one period: the boundary is still moving
    capped = run(addon, sphere)
    assert capped.result.report["reason"] == "step cap"
    assert "stopped at the step cap" in capped.line() and "raise Max Steps" in capped.line()
    assert addon.results.report_level([capped.summary]) == 'WARNING'
    # A small disc in label 9 on the sphere's side, the six faces around a vertex (0.3 deep): below a vanishing depth
    # of 0.1 sqrt(area), it vanishes, and the line says so in the user's label value.
    centres = polygon_centres(sphere)
    labels = wavy_split(sphere) * 4 + 3
    disc = np.linalg.norm(centres - [1, 0, 0], axis=1) < 0.3
    assert disc.sum() == 6
    scene.vanishing_depth = 0.1
    labels[disc] = 9
    set_face_int_attribute(sphere, "parts_with_disc", labels)
    scene.attribute_name = "parts_with_disc"
    scene.max_steps = -1  # the automatic cap
    job = run(addon, sphere)
    report = job.result.report
    assert report["converged"]
    vanished = [e["label"] for e in report["events"] if e["kind"] == "vanished"]
    assert vanished == [9]
    line = job.line()
    assert "segment 9 vanished" in line and "step cap" not in line
    assert addon.results.report_level([job.summary]) == 'INFO'
