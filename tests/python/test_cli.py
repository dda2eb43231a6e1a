"""The `segrefine` executable (evaluate, segment) and the mesh/label readers behind it: exit codes, one-line reasons,
JSON shape. Meshes are generated here; nothing depends on ../shared."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import _segrefine

REPO = Path(__file__).resolve().parents[2]
EXE = Path(os.environ.get("SEGREFINE_BUILD", REPO / "build")) / "segrefine"
METRICS = {"CD", "GCEf", "LCEf", "GCEa", "LCEa", "HD", "Rm", "Rf", "RI"}


def run(*args):
    return subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True, timeout=120)


def dumbbell(rings=40, sectors=24):
    """Closed outward-oriented surface of revolution about z in [0, 5]: two unit spheres (centres z = 1 and 4) joined
    by a neck of radius 0.25, with a pole vertex at each end."""
    z = np.linspace(0, 5, rings + 2)[1:-1]
    sphere = lambda centre: np.sqrt(np.clip(1 - (z - centre) ** 2, 0, None))  # noqa: E731
    radius = np.maximum(np.maximum(sphere(1), sphere(4)), 0.25)
    angle = 2 * np.pi * np.arange(sectors) / sectors
    ring_points = np.stack([np.outer(radius, np.cos(angle)), np.outer(radius, np.sin(angle)),
                            np.repeat(z[:, None], sectors, 1)], axis=-1).reshape(-1, 3)
    V = np.vstack([[0, 0, 0], ring_points, [0, 0, 5]]).astype(np.float64)
    top = len(V) - 1
    ring = lambda r, s: 1 + r * sectors + s % sectors  # noqa: E731
    F = [[0, ring(0, s + 1), ring(0, s)] for s in range(sectors)]
    for r in range(rings - 1):
        for s in range(sectors):
            F += [[ring(r, s), ring(r, s + 1), ring(r + 1, s + 1)], [ring(r, s), ring(r + 1, s + 1), ring(r + 1, s)]]
    F += [[top, ring(rings - 1, s), ring(rings - 1, s + 1)] for s in range(sectors)]
    return V, np.array(F, dtype=np.int32)


def write_off(path, V, F):
    lines = ["OFF", f"{len(V)} {len(F)} 0"] + [f"{x!r} {y!r} {z!r}" for x, y, z in V] + [f"3 {a} {b} {c}" for a, b, c in F]
    path.write_text("\n".join(lines) + "\n")


def write_seg(path, labels):
    path.write_text("".join(f"{int(x)}\n" for x in labels))


@pytest.fixture
def mesh_files(tmp_path):
    V, F = dumbbell()
    write_off(tmp_path / "m.off", V, F)
    halves = (V[F].mean(axis=1)[:, 2] > 2.5).astype(int)
    thirds = np.digitize(V[F].mean(axis=1)[:, 2], [1.5, 3.5])
    write_seg(tmp_path / "halves.seg", halves)
    write_seg(tmp_path / "thirds.seg", thirds)
    return tmp_path, V, F


def assert_bad_input(result, *fragments):
    assert result.returncode == 2, result
    assert result.stdout == ""
    message = result.stderr.rstrip("\n")
    assert "\n" not in message and "Traceback" not in message
    for fragment in fragments:
        assert fragment in message, message


def test_the_mesh_generator_is_closed_and_outward():
    V, F = dumbbell()
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    assert (np.unique(edges, axis=0, return_counts=True)[1] == 2).all()
    signed_volume = np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() / 6
    assert signed_volume > 0


def test_help_and_usage():
    result = run("--help")
    assert result.returncode == 0 and "evaluate" in result.stdout and "segment" in result.stdout
    for command in ["evaluate", "segment"]:
        result = run(command, "--help")
        assert result.returncode == 0 and result.stdout.startswith(f"usage: segrefine {command} MESH"), result
    assert run().returncode == 2
    assert_bad_input(run("frobnicate"), "unknown command 'frobnicate'")


def test_evaluate_prints_scores_per_reference_and_their_mean(mesh_files):
    d, V, F = mesh_files
    result = run("evaluate", d / "m.off", "--labels", d / "halves.seg", "--truth", d / "halves.seg", d / "thirds.seg")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["faces"] == len(F)
    assert [r["truth"] for r in report["references"]] == [str(d / "halves.seg"), str(d / "thirds.seg")]
    same, other = report["references"]
    assert METRICS <= set(same) and same["CD_defined"] is True
    assert all(same[k] == 0 for k in METRICS)
    assert all(other[k] > 0 for k in METRICS)
    for k in METRICS:
        assert report["mean"][k] == pytest.approx((same[k] + other[k]) / 2, rel=1e-8, abs=1e-12)
    assert report["mean"]["CD_references"] == 2
    # The executable and the module compute the same numbers.
    halves = np.loadtxt(d / "halves.seg", dtype=np.int64)
    thirds = np.loadtxt(d / "thirds.seg", dtype=np.int64)
    direct = _segrefine.evaluate_segmentation(V, F, halves, thirds)
    for k in METRICS:
        assert other[k] == pytest.approx(direct[k], rel=1e-9)


def test_evaluate_reports_undefined_cut_discrepancy_as_null(mesh_files):
    d, V, F = mesh_files
    write_seg(d / "one.seg", np.zeros(len(F), dtype=int))
    result = run("evaluate", d / "m.off", "--labels", d / "one.seg", "--truth", d / "halves.seg")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["references"][0]["CD"] is None and report["references"][0]["CD_defined"] is False
    assert report["mean"]["CD"] is None and report["mean"]["CD_references"] == 0
    assert report["references"][0]["Rm"] == 0 and report["references"][0]["Rf"] == pytest.approx(0.5, abs=0.01)


def test_evaluate_bad_labels(mesh_files):
    d, V, F = mesh_files
    mesh, good = d / "m.off", d / "halves.seg"
    lines = good.read_text().splitlines()
    (d / "word.seg").write_text("\n".join(lines[:2] + ["seven"] + lines[3:]) + "\n")
    assert_bad_input(run("evaluate", mesh, "--labels", d / "word.seg", "--truth", good),
                     f"{d / 'word.seg'}:3: 'seven' is not an integer label")
    (d / "short.seg").write_text("\n".join(lines[:-5]) + "\n")
    assert_bad_input(run("evaluate", mesh, "--labels", good, "--truth", d / "short.seg"),
                     f"{d / 'short.seg'}:{len(F) - 4}: file ends after {len(F) - 5} labels, the mesh has {len(F)} faces")
    (d / "long.seg").write_text("\n".join(lines + ["0"]) + "\n")
    assert_bad_input(run("evaluate", mesh, "--labels", d / "long.seg", "--truth", good),
                     f"{d / 'long.seg'}:{len(F) + 1}: more labels than the mesh's {len(F)} faces")
    (d / "negative.seg").write_text("\n".join(["-4"] + lines[1:]) + "\n")
    assert_bad_input(run("evaluate", mesh, "--labels", d / "negative.seg", "--truth", good),
                     f"{d / 'negative.seg'}:1: label -4 is negative")
    (d / "unlabelled.seg").write_text("\n".join(["-1"] + lines[1:]) + "\n")
    assert run("evaluate", mesh, "--labels", d / "unlabelled.seg", "--truth", good).returncode == 0
    assert_bad_input(run("evaluate", mesh, "--labels", d / "absent.seg", "--truth", good),
                     f"{d / 'absent.seg'}: cannot open for reading")


def test_evaluate_bad_mesh_and_options(mesh_files):
    d, V, F = mesh_files
    good = d / "halves.seg"
    assert_bad_input(run("evaluate", d / "absent.off", "--labels", good, "--truth", good),
                     f"{d / 'absent.off'}: cannot open")
    (d / "empty.off").write_text("")
    assert_bad_input(run("evaluate", d / "empty.off", "--labels", good, "--truth", good), "empty.off: file is empty")
    (d / "junk.off").write_text("this is not a mesh\n")
    assert_bad_input(run("evaluate", d / "junk.off", "--labels", good, "--truth", good),
                     "junk.off:1: not an OFF file: it starts with 'this'")
    (d / "m.stl").write_text("solid\n")
    assert_bad_input(run("evaluate", d / "m.stl", "--labels", good, "--truth", good), "unsupported mesh format 'stl'")
    assert_bad_input(run("evaluate", d / "m.off", "--labels", good, "--truth", good, "--colour", "red"),
                     "unknown option --colour")
    assert_bad_input(run("evaluate", d / "m.off", "--labels", good), "missing --truth")
    assert_bad_input(run("evaluate", "--labels", good, "--truth", good), "missing MESH")


def test_segment_gives_a_few_segments(mesh_files):
    d, V, F = mesh_files
    result = run("segment", d / "m.off", "--segments", 3, "--out", d / "auto.seg")
    assert result.returncode == 0, result.stderr
    labels = np.loadtxt(d / "auto.seg", dtype=np.int64)
    assert labels.shape == (len(F),)
    assert 2 <= len(np.unique(labels)) <= 8
    assert (np.unique(labels) == np.arange(len(np.unique(labels)))).all()
    # Deterministic, and the same as the module's.
    np.testing.assert_array_equal(_segrefine.segment_sdf(V, F, clusters=3), labels)
    assert run("segment", d / "m.off", "--segments", 3, "--out", d / "again.seg").returncode == 0
    assert (d / "again.seg").read_text() == (d / "auto.seg").read_text()


def test_segment_bad_input(mesh_files):
    d, V, F = mesh_files
    assert_bad_input(run("segment", d / "m.off", "--segments", "many", "--out", d / "x.seg"),
                     "--segments: 'many' is not an integer")
    assert_bad_input(run("segment", d / "m.off", "--segments", 0, "--out", d / "x.seg"), "--segments: must lie in [1, 50]")
    assert_bad_input(run("segment", d / "m.off", "--smoothing", 1.5, "--out", d / "x.seg"), "--smoothing")
    assert_bad_input(run("segment", d / "m.off", "--out"), "--out needs a value")
    assert_bad_input(run("segment", d / "m.off"), "missing --out")
    flipped = F.copy()
    flipped[7] = flipped[7, ::-1]
    write_off(d / "flipped.off", V, flipped)
    assert_bad_input(run("segment", d / "flipped.off", "--out", d / "x.seg"), "flipped.off: face 7 cannot join")


def test_read_mesh_formats_agree(tmp_path):
    # A unit cube as quads in OBJ and PLY, triangles in OFF: quads become fans (2 triangles each, in order).
    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=np.float64)
    quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    fans = np.array([t for q in quads for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]])], dtype=np.int32)
    (tmp_path / "cube.obj").write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners) +
                                       "".join("f " + " ".join(str(i + 1) for i in q) + "\n" for q in quads))
    (tmp_path / "cube.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 6\nproperty list uchar int vertex_indices\nend_header\n" +
        "".join(f"{x} {y} {z}\n" for x, y, z in corners) + "".join("4 " + " ".join(map(str, q)) + "\n" for q in quads))
    write_off(tmp_path / "cube.off", corners, fans)
    for name in ["cube.obj", "cube.ply", "cube.off"]:
        V, F = _segrefine.read_mesh(str(tmp_path / name))
        assert V.dtype == np.float64 and F.dtype == np.int32 and V.shape == (8, 3), name
        np.testing.assert_array_equal(V, corners, err_msg=name)
        np.testing.assert_array_equal(F, fans, err_msg=name)
    (tmp_path / "line.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n")
    with pytest.raises(ValueError, match="line.off:6: face 0 has 2 corners"):
        _segrefine.read_mesh(str(tmp_path / "line.off"))
    with pytest.raises(ValueError, match="nothing.ply: cannot open for reading"):
        _segrefine.read_mesh(str(tmp_path / "nothing.ply"))


def test_module_entry_points_validate(mesh_files):
    d, V, F = mesh_files
    labels = np.zeros(len(F), dtype=np.int32)
    with pytest.raises(ValueError, match=r"truth must have shape"):
        _segrefine.evaluate_segmentation(V, F, labels, labels[:-1])
    with pytest.raises(ValueError, match=r"clusters must lie in \[1, 50\], got 0"):
        _segrefine.segment_sdf(V, F, clusters=0)
    scores = _segrefine.evaluate_segmentation(V, F, labels, labels)
    assert set(scores) == METRICS | {"CD_defined"} and scores["CD_defined"] is False
