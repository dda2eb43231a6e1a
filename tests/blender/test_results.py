# SPDX-License-Identifier: GPL-3.0-or-later
"""The results of a run as the results box shows them, with the compiled core: a segment that vanishes is named by
the user's label (a material), boundary lengths, the outcome and its advice, wall time, the mesh used."""
import bpy
import numpy as np
import pytest
from helpers import polygon_centres, sphere_object


@pytest.fixture
def painted(scene):
    """A sphere in two materials split along a wavy line, with a small disc in a third one (it vanishes: the six
    faces around a vertex, 0.3 deep, below a vanishing depth of 0.1 sqrt(area))."""
    obj = sphere_object(subdivisions=3)
    for name in ("Skin", "Shirt", "Button"):
        obj.data.materials.append(bpy.data.materials.new(name))
    centres = polygon_centres(obj)
    labels = (centres[:, 2] > 0.3 * np.sin(3 * np.arctan2(centres[:, 1], centres[:, 0]))).astype(np.int32)
    labels[np.linalg.norm(centres - [1, 0, 0], axis=1) < 0.3] = 2
    obj.data.polygons.foreach_set("material_index", labels)
    scene.segrefine.segmentation_source = 'MATERIAL'
    scene.segrefine.vanishing_depth = 0.1
    return obj


def test_results_name_the_vanished_segment(addon, painted, capfd):
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    summary = addon.outputs.last_results(painted)
    assert summary["segments_before"] == 3 and summary["segments_after"] == 2
    assert summary["vanished"] == ["Button"] and summary["split"] == [] and summary["merged"] == []
    assert summary["converged"] and summary["advice"] == ""
    # World-space lengths: the initial boundary zigzags along edges, the refined one is shorter.
    assert 0 < summary["length_after"] < summary["length_before"]
    assert summary["seconds"] > 0 and summary["mesh"] == "evaluated mesh (no modifiers)"
    # The size rule in world units: 3 mean edges of this coarse sphere, more than 6% of sqrt(its area).
    assert summary["vanishing_depth"] > 0.06 * np.sqrt(4 * np.pi)
    assert summary["warnings"] == ["segment Button vanished (a segment at most %.3g deep may; turn on Keep Segments to "
                                   "keep every segment)" % summary["vanishing_depth"]]
    rows = [text for text, _ in addon.results.rows(summary)]
    assert rows[:3] == ["Segments: 3 \u2192 2", "Vanished: Button", "Flow \u203a Keep All keeps every segment"]
    assert rows[4].startswith("Converged in") and rows[4].endswith(" s")
    out = capfd.readouterr()
    assert "segment Button vanished" in out.out + out.err


def test_results_say_what_to_do_at_the_step_cap(addon, painted):
    bpy.context.scene.segrefine.max_steps = 40
    bpy.context.scene.segrefine.mesh_source = 'BASE'
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    summary = addon.outputs.last_results(painted)
    assert not summary["converged"] and summary["steps"] == 40
    assert "raise Max Steps" in summary["advice"] and summary["mesh"] == "base mesh"
    assert summary["warnings"][0].startswith("Stopped at the step cap (40 steps)")


def test_a_second_run_replaces_the_results(addon, painted):
    bpy.context.scene.segrefine.keep_segments = True
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    summary = addon.outputs.last_results(painted)
    assert summary["vanished"] == [] and summary["segments_after"] == 3 and summary["warnings"] == []


def test_the_redo_options_override_the_panel_for_one_run(addon, painted):
    assert bpy.ops.segrefine.refine(keep_segments=True) == {'FINISHED'}
    assert addon.outputs.last_results(painted)["vanished"] == []
    assert not bpy.context.scene.segrefine.keep_segments


@pytest.mark.parametrize("balloon", [1.0, -1.0])
def test_a_seed_the_balloon_cannot_grow_says_so(addon, scene, balloon):
    # A seed of geodesic radius 0.3 on the unit sphere, the rest unlabelled: its boundary bends by cot 0.3 = 3.2, more
    # than a balloon of 1 pushes, so it shrinks away, and the results say to raise Balloon; a shrinking balloon
    # (-1) is meant to shrink it and says nothing of the kind.
    obj = sphere_object(subdivisions=4)
    seed = np.where(polygon_centres(obj)[:, 2] > np.cos(0.3), 0, -1).astype(np.int32)
    obj.data.attributes.new("seed", 'INT', 'FACE').data.foreach_set("value", seed)
    settings = scene.segrefine
    settings.segmentation_source, settings.attribute_name = 'ATTRIBUTE', "seed"
    settings.criterion, settings.balloon = 'CONSTRICTION', balloon
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    summary = addon.outputs.last_results(obj)
    assert summary["vanished"] == ["0"] and summary["converged"]
    assert summary["balloon_too_weak"] == (balloon > 0)
    assert (addon.results.BALLOON_ADVICE in summary["warnings"]) == (balloon > 0)
    assert any(text.startswith("Raise Balloon") for text, _ in addon.results.rows(summary)) == (balloon > 0)


def test_a_model_in_millimetres_grows_under_a_balloon_of_one(addon, scene):
    # The balloon is in inverse world units: on a sphere of radius 1000 (a model in millimetres) a balloon of 1 is
    # 1000 times its curvature, so the front crosses the sphere within a few steps of its automatic time step. The
    # run ends with the seed grown over the whole sphere, not in "the level-set flow diverged".
    obj = sphere_object(subdivisions=3, radius=1000.0)
    seed = np.where(polygon_centres(obj)[:, 2] > 0, 0, -1).astype(np.int32)
    obj.data.attributes.new("seed", 'INT', 'FACE').data.foreach_set("value", seed)
    settings = scene.segrefine
    settings.segmentation_source, settings.attribute_name = 'ATTRIBUTE', "seed"
    settings.balloon = 1.0
    assert bpy.ops.segrefine.refine() == {'FINISHED'}
    summary = addon.outputs.last_results(obj)
    # The unlabelled rest is no segment: its going is what the balloon is for, said once and not as a loss.
    assert summary["converged"] and summary["vanished"] == [] and summary["unlabelled_taken"]
    assert not summary["warnings"] and not summary["balloon_too_weak"]
    assert ("The segments took all of the unlabelled region", 'NONE') in addon.results.rows(summary)
    assert "unlabelled region taken" in addon.results.line(obj.name, summary)
