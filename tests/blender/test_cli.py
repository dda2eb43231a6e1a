# SPDX-License-Identifier: GPL-3.0-or-later
"""cli.py in background Blender: the core's option names, spellings and defaults, allowed values in --help, the curve
region, and a refusal when nothing would be saved. These need the compiled module (its option list)."""
import json
import os
import subprocess

import bpy
import pytest
from helpers import sphere_object
from test_refine_native import blender_command
from test_region_polyline import circle, poly_curve


@pytest.fixture
def scene_file(scene, tmp_path):
    sphere_object("Ball", subdivisions=3)
    poly_curve("Loop", circle(0.8, 0.6 * 1.0))
    path = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return str(path)


def cli(addon, scene_file, *arguments):
    script = os.path.join(os.path.dirname(addon.__file__), "cli.py")
    return subprocess.run(blender_command(scene_file, "--python", script, "--", *arguments),
                          capture_output=True, text=True, timeout=300)


def test_help_lists_the_core_flags_and_the_allowed_values(addon, scene_file):
    done = cli(addon, scene_file, "--help")
    assert done.returncode == 0, done.stderr
    text = " ".join(done.stdout.split())  # argparse wraps the lines
    schema = {option["name"]: option for option in addon.native.get().options_schema()}
    defaults = addon.native.get().refine_defaults()
    for name in addon.options.PANEL_OPTIONS:
        assert schema[name]["flag"] + " " in text, name
        default = str(defaults[name]).lower() if isinstance(defaults[name], bool) else str(defaults[name])
        # argparse may break a line after a hyphen: compared without spaces
        assert "%s(default%s" % ("".join(schema[name]["help"].split()), default) in "".join(text.split()), name
    assert "--band N" in text and "--reinit N" in text and "--band-rings" not in text
    assert "--criterion {concavity,colour,constriction} " in text  # not 'custom': it needs an indicator
    assert "--scheme {%s}" % ",".join(schema["scheme"]["allowed"]) in text
    assert "{FACE_MAPS,ATTRIBUTE,MATERIAL,FACE_SETS,SELECTION,VERTEX_GROUP,COLOUR_REGIONS,CURVE}" in text
    assert "--mesh {EVALUATED,BASE}" in text and "--colour-source {NONE,ATTRIBUTE,IMAGE}" in text
    assert "--curve CURVE" in text


def test_a_run_that_saves_nothing_is_refused(addon, scene_file):
    done = cli(addon, scene_file, "--object", "Ball", "--curve", "Loop")
    assert done.returncode == 2 and "nothing would be saved" in done.stderr
    assert "Ball:" not in done.stdout  # refused before refining


def test_the_curve_region_with_the_core_spellings(addon, scene_file, tmp_path):
    report = tmp_path / "report.json"
    done = cli(addon, scene_file, "--object", "Ball", "--curve", "Loop", "--criterion", "constriction",
               "--scheme", "semi-implicit", "--band", "4", "--max-steps", "300", "--report", str(report))
    assert done.returncode == 0, done.stdout + done.stderr
    results = json.loads(report.read_text())["Ball"]
    assert results["results"]["segments_before"] == 1 and results["steps"] > 0
    bad = cli(addon, scene_file, "--object", "Ball", "--curve", "Loop", "--scheme", "implicit", "--report",
              str(report))
    assert bad.returncode == 2 and "invalid choice: 'implicit'" in bad.stderr
