"""`segrefine refine`: outputs in the command line's formats, criteria options, exit code 2 with one-line reasons."""
import json

import numpy as np
import pytest

from meshes import cube, icosphere
from test_cli import dumbbell, run, write_off, write_seg


@pytest.fixture
def problem(tmp_path):
    V, F = dumbbell()
    write_off(tmp_path / "m.off", V, F)
    # A boundary on the upper sphere, away from the neck (z = 2.5): the neck is where it should go.
    write_seg(tmp_path / "in.seg", (V[F].mean(axis=1)[:, 2] > 3.2).astype(int))
    return tmp_path, V, F


def test_refine_writes_labels_curves_and_report(problem):
    d, V, F = problem
    result = run("refine", d / "m.off", "--labels", d / "in.seg", "--out-labels", d / "out.seg", "--out-curves",
                 d / "out.obj", "--report", d / "r.json", "--criterion", "constriction", "--max-steps", "3000")
    assert result.returncode == 0, result.stderr
    labels = np.loadtxt(d / "out.seg", dtype=int)
    assert labels.shape == (len(F),) and set(np.unique(labels)) == {0, 1}
    report = json.loads((d / "r.json").read_text())
    for key in ("steps", "converged", "reason", "seconds", "band_size", "curve_count", "curve_length",
                "energy_before", "energy_after", "events"):
        assert key in report
    assert report["max_steps"] == 3000 and report["steps"] <= 3000
    seconds = report["seconds"]
    assert seconds["steps"] + seconds["reinitialise"] + seconds["periods"] <= seconds["flow"] * 1.01 + 1e-3
    assert report["curve_count"] == 1 and report["energy_after"] < report["energy_before"]
    lines = (d / "out.obj").read_text().splitlines()
    points = np.array([[float(x) for x in line.split()[1:]] for line in lines if line.startswith("v ")])
    polylines = [line for line in lines if line.startswith("l ")]
    assert len(polylines) == 1
    ids = [int(x) for x in polylines[0].split()[1:]]
    assert ids[0] == ids[-1]  # closed
    # Under g = 1 the loop slides from z = 3.2 down to the neck (radius 0.25 between z = 1.97 and 3.03).
    assert report["converged"]
    assert 1.9 < points[:, 2].mean() < 3.1
    assert np.abs(np.linalg.norm(points[:, :2], axis=1) - 0.25).max() < 0.01


def test_colour_criterion_from_a_region(problem):
    d, V, F = problem
    colours = np.where(V[:, 2:3] > 2.5, [0.9, 0.2, 0.1], [0.1, 0.3, 0.9])
    np.savetxt(d / "c.txt", colours)
    upper = np.flatnonzero(V[F].mean(axis=1)[:, 2] > 4.5)
    (d / "region.txt").write_text(" ".join(map(str, upper)))
    result = run("refine", d / "m.off", "--region", d / "region.txt", "--criterion", "colour", "--colours",
                 d / "c.txt", "--balloon", "5", "--out-labels", d / "out.seg", "--max-steps", "4000")
    assert result.returncode == 0, result.stderr
    labels = np.loadtxt(d / "out.seg", dtype=int)
    centroids = V[F].mean(axis=1)[:, 2]
    # The region grows over the red half and stops at the colour edge (z = 2.5), within a ring (0.12).
    assert np.all(labels[centroids > 2.65] == 0)
    assert np.all(labels[centroids < 2.35] == -1)


def test_a_balloon_over_all_of_the_unlabelled_region_says_so_once(problem):
    # The region grows over the whole dumbbell: the unlabelled rest going is what the balloon is for, not a segment
    # that vanished (no "segment -1", no advice to keep segments).
    d, V, F = problem
    upper = np.flatnonzero(V[F].mean(axis=1)[:, 2] > 2.5)
    (d / "region.txt").write_text(" ".join(map(str, upper)))
    result = run("refine", d / "m.off", "--region", d / "region.txt", "--balloon", "20", "--out-labels",
                 d / "out.seg")
    assert result.returncode == 0, result.stderr
    assert np.all(np.loadtxt(d / "out.seg", dtype=int) == 0)
    assert result.stderr.splitlines() == ["segrefine: the segments took all of the unlabelled region"]


@pytest.mark.parametrize("content, reason", [
    ("0.5 0.5\n", "c.txt:1: expected three numbers 'r g b'"),
    ("0.5 0.5 nan\n", "c.txt:1: colour values must lie in [0, 1]"),
    ("0.5 0.5 1.5\n", "c.txt:1: colour values must lie in [0, 1]"),
    ("0.5 0.5 0.5\n", "1 colours for"),
])
def test_bad_colour_files_exit_2_with_a_reason(problem, content, reason):
    d, V, F = problem
    (d / "c.txt").write_text(content)
    result = run("refine", d / "m.off", "--labels", d / "in.seg", "--criterion", "colour", "--colours", d / "c.txt")
    assert result.returncode == 2
    assert reason in result.stderr and len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args, reason", [
    (["--criterion", "shape"], "--criterion: concavity, colour or constriction"),
    (["--criterion", "colour"], "--criterion colour needs --colours FILE"),
    (["--scheme", "implicit"], "--scheme: semi-implicit or explicit"),
    (["--band", "2"], "band_rings must be at least 3"),
    (["--max-steps", "many"], "--max-steps"),
])
def test_bad_options_exit_2(problem, args, reason):
    d, V, F = problem
    result = run("refine", d / "m.off", "--labels", d / "in.seg", *args)
    assert result.returncode == 2
    assert reason in result.stderr


def test_labels_and_region_are_exclusive_and_region_ids_checked(problem):
    d, V, F = problem
    (d / "region.txt").write_text(f"0 1 {len(F)}")
    result = run("refine", d / "m.off", "--region", d / "region.txt")
    assert result.returncode == 2 and f"'{len(F)}' is not a face id" in result.stderr
    result = run("refine", d / "m.off", "--labels", d / "in.seg", "--region", d / "region.txt")
    assert result.returncode == 2 and "exactly one of --labels and --region" in result.stderr


def test_stderr_names_a_vanished_segment_and_the_size_rule(tmp_path):
    V, F = icosphere(5)
    z = V[F].mean(axis=1)[:, 2]
    write_off(tmp_path / "m.off", V, F)
    write_seg(tmp_path / "in.seg", np.where(z > 0.15, 0, np.where(z < -0.15, 2, 1)))  # a thin band that vanishes
    result = run("refine", tmp_path / "m.off", "--labels", tmp_path / "in.seg", "--report", tmp_path / "r.json")
    assert result.returncode == 0, result.stderr
    depth = json.loads((tmp_path / "r.json").read_text())["search"]["vanishing_depth"]
    assert result.stderr == ("segrefine: segment 1 vanished (a segment at most %.6g deep may; --keep-segments keeps "
                             "every segment)\n" % depth)


def test_refine_says_when_the_mesh_is_too_coarse_for_its_segments(tmp_path):
    V, F, sides = cube()
    write_off(tmp_path / "cube.off", V, F)
    write_seg(tmp_path / "sides.seg", sides)
    result = run("refine", tmp_path / "cube.off", "--labels", tmp_path / "sides.seg", "--out-labels",
                 tmp_path / "out.seg", "--report", tmp_path / "r.json")
    assert result.returncode == 0, result.stderr
    assert (np.loadtxt(tmp_path / "out.seg", dtype=int) == sides).all(), "every side kept, in the input's faces"
    faces = json.loads((tmp_path / "r.json").read_text())["working_faces"]
    assert faces > len(F) and "too coarse for its segments: refined on %d faces" % faces in result.stderr
