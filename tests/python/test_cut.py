"""_segrefine.cut and `segrefine cut` on refine's own output: the cut mesh covers the input exactly, its parts are
manifold patches bounded by the curves, labels follow refine's vertex labels, attributes interpolate exactly, and
the command line writes meshes CGAL's readers take back. Meshes are generated here; nothing depends on ../shared."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import _segrefine
import meshes

REPO = Path(__file__).resolve().parents[2]
EXE = Path(os.environ.get("SEGREFINE_BUILD", REPO / "build")) / "segrefine"


def edges_with_counts(F):
    edges = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    return np.unique(edges, axis=0, return_counts=True)


def part(cut, label):
    """The faces of one label as a mesh of their own (extract_part: a pinched vertex once per fan)."""
    V, F, vertices, _ = _segrefine.extract_part(cut["V"], cut["F"], cut["face_labels"], label)
    return V, F, vertices


def validate(V, F):
    """Raises ValueError unless build_topology accepts the mesh (manifold, one fan per vertex, no face below its
    zero-area floor): cut with no curves runs exactly that check."""
    _segrefine.cut(V, F, [], np.zeros(len(V), np.int32))


def euler_characteristic(V, F):
    return len(V) - len(edges_with_counts(F)[0]) + len(F)


@pytest.fixture(scope="module")
def sphere_thirds():
    """An icosphere in three segments (two meridian cuts and the equator of one half): junctions at the poles'
    sides, every boundary crossing faces after refinement."""
    V, F = meshes.icosphere(3)
    c = V[F].mean(axis=1)
    labels = np.where(c[:, 0] < 0, 0, np.where(c[:, 2] < 0.2, 1, 2)).astype(np.int32)
    refined = _segrefine.refine(V, F, labels, criterion="constriction", max_steps=200)
    return V, F, refined


def test_the_parts_cover_the_mesh_and_are_discs_bounded_by_the_curves(sphere_thirds):
    V, F, refined = sphere_thirds
    cut = _segrefine.cut(V, F, refined["curves"], refined["vertex_labels"])
    total = meshes.face_areas(V, F).sum()
    areas = meshes.face_areas(cut["V"], cut["F"])
    assert abs(areas.sum() - total) <= 1e-12 * total
    labels = np.unique(cut["face_labels"])
    assert set(labels) == set(np.unique(refined["vertex_labels"]))
    assert abs(sum(areas[cut["face_labels"] == label].sum() for label in labels) - total) <= 1e-12 * total
    # Conforming: the cut of a closed mesh is closed (a T-junction leaves edges with one face), still a sphere.
    edges, counts = edges_with_counts(cut["F"])
    assert np.all(counts == 2)
    assert euler_characteristic(cut["V"], cut["F"]) == 2
    validate(cut["V"], cut["F"])  # and no triangle is degenerate
    # Every curve edge separates two labels, and each part is a disc whose boundary edges are curve edges: so a
    # part's boundary is exactly the curves around it.
    edge_faces = {}
    for f, face in enumerate(cut["F"]):
        for k in range(3):
            edge_faces.setdefault(tuple(sorted((face[k], face[(k + 1) % 3]))), []).append(f)
    curve_edges = {tuple(e) for e in cut["curve_edges"]}
    for e in curve_edges:
        a, b = edge_faces[e]
        assert cut["face_labels"][a] != cut["face_labels"][b]
    for label in labels:
        Vp, Fp, used = part(cut, label)
        validate(Vp, Fp)
        assert euler_characteristic(Vp, Fp) == 1
        part_edges, part_counts = edges_with_counts(Fp)
        boundary = {tuple(sorted(used[e])) for e in part_edges[part_counts == 1]}
        assert boundary and boundary <= curve_edges
    # The curve points are vertices of the cut: every curve point is at a curve-edge vertex.
    ends = cut["V"][np.unique(cut["curve_edges"])]
    for curve in refined["curves"]:
        distance = np.linalg.norm(curve["points"][:, None, :] - ends[None, :, :], axis=2).min(axis=1)
        assert distance.max() <= 1e-6 * meshes.mean_edge_length(V, F)


def test_labels_follow_refines_vertex_labels(sphere_thirds):
    V, F, refined = sphere_thirds
    cut = _segrefine.cut(V, F, refined["curves"], refined["vertex_labels"])
    on_curve = np.zeros(len(cut["V"]), bool)
    on_curve[cut["curve_edges"].ravel()] = True
    for k in range(3):
        corner = cut["F"][:, k]
        mask = (corner < len(V)) & ~on_curve[corner]
        assert np.array_equal(cut["face_labels"][mask], refined["vertex_labels"][corner[mask]])
    # Input vertices keep their ids and positions; new ones come from an edge or a face.
    assert np.array_equal(cut["V"][:len(V)], V)
    assert set(np.unique(cut["origin_kind"][len(V):])) <= {1, 2}
    assert np.all(cut["origin_kind"][:len(V)] == 0)
    assert np.all(np.isin(cut["face_parents"], np.arange(len(F))))


def test_a_linear_field_and_split_corner_uvs_interpolate_exactly(sphere_thirds):
    V, F, refined = sphere_thirds
    field = np.column_stack([2 * V[:, 0] - 3 * V[:, 1] + V[:, 2], V[:, 1] - 0.5 * V[:, 2]])
    # Corner UVs with a seam: faces whose centroid has y > 0 are shifted by 10 in u.
    shift = np.where(V[F].mean(axis=1)[:, 1] > 0, 10.0, 0.0)
    uv = np.stack([V[F][:, :, 0] + shift[:, None], V[F][:, :, 1]], axis=-1)  # (m, 3, 2)
    cut = _segrefine.cut(V, F, refined["curves"], refined["vertex_labels"], vertex_data=field, corner_data=uv)
    W = cut["V"]
    assert np.abs(cut["vertex_data"] - np.column_stack([2 * W[:, 0] - 3 * W[:, 1] + W[:, 2],
                                                        W[:, 1] - 0.5 * W[:, 2]])).max() < 1e-14
    # Origins reproduce the positions the same way callers interpolate their own attributes.
    rebuilt = (cut["origin_weights"][:, :, None] * V[cut["origin_vertices"]]).sum(axis=1)
    assert np.abs(rebuilt - W).max() == 0
    corners = W[cut["F"]]  # (m', 3, 3)
    expected = np.stack([corners[:, :, 0] + shift[cut["face_parents"]][:, None], corners[:, :, 1]], axis=-1)
    assert cut["corner_data"].shape == (len(cut["F"]), 3, 2)
    assert np.abs(cut["corner_data"] - expected).max() < 1e-13
    # corner_barycentric places every corner in its parent face.
    parents = V[F[cut["face_parents"]]]  # (m', 3 parent corners, 3)
    assert np.abs(np.einsum("fkj,fjd->fkd", cut["corner_barycentric"], parents) - corners).max() < 1e-14


def test_a_curve_ending_on_the_mesh_boundary_gives_two_discs():
    V, F = meshes.grid(12)
    labels = (V[F].mean(axis=1)[:, 0] > 0.43).astype(np.int32)
    refined = _segrefine.refine(V, F, labels, max_steps=0, search_width=0, fidelity=0)  # the initial boundary
    (curve,) = refined["curves"]
    assert not curve["closed"] and np.allclose(curve["points"][[0, -1], 1], [0, 1])  # from y = 0 to y = 1
    cut = _segrefine.cut(V, F, refined["curves"], refined["vertex_labels"])
    assert abs(meshes.face_areas(cut["V"], cut["F"]).sum() - 1) < 1e-12
    assert len(cut["curve_edges"]) == len(curve["points"]) - 1
    for label in (0, 1):
        Vp, Fp, used = part(cut, label)
        validate(Vp, Fp)
        assert euler_characteristic(Vp, Fp) == 1
        # Its boundary edges are curve edges or edges on the square's boundary, and it holds the whole curve.
        edges, counts = edges_with_counts(Fp)
        ends = Vp[edges[counts == 1]][:, :, :2]  # (k, 2 ends, xy)
        on_square = ((ends == 0) | (ends == 1)).all(axis=1) & (ends[:, 0] == ends[:, 1])
        curve_edges = {tuple(e) for e in cut["curve_edges"]}
        along_curve = np.array([tuple(sorted(used[e])) in curve_edges for e in edges[counts == 1]])
        assert np.all(along_curve | on_square.any(axis=1))
        assert along_curve.sum() == len(curve_edges)
    # With no curves the cut is the input itself.
    same = _segrefine.cut(V, F, [], np.zeros(len(V), np.int32))
    assert np.array_equal(same["F"], F) and np.all(same["face_labels"] == 0)


def test_bad_input_raises_value_error(sphere_thirds):
    V, F, refined = sphere_thirds
    curves, labels = refined["curves"], refined["vertex_labels"]
    with pytest.raises(ValueError, match="vertex_labels"):
        _segrefine.cut(V, F, curves, labels[:-1])
    with pytest.raises(ValueError, match="do not separate the labels"):
        _segrefine.cut(V, F, curves[1:], labels)
    with pytest.raises(ValueError, match=r"curves\[0\]: missing 'edge_t'"):
        _segrefine.cut(V, F, [{k: v for k, v in curves[0].items() if k != "edge_t"}], labels)
    with pytest.raises(ValueError, match="must be a dict"):
        _segrefine.cut(V, F, [np.zeros(3)], labels)
    broken = dict(curves[0], edge_t=curves[0]["edge_t"] + 2)
    with pytest.raises(ValueError, match="outside"):
        _segrefine.cut(V, F, [broken] + curves[1:], labels)
    with pytest.raises(ValueError, match="snap_tolerance"):
        _segrefine.cut(V, F, curves, labels, snap_tolerance=0.5)
    with pytest.raises(ValueError, match="corner_data"):
        _segrefine.cut(V, F, curves, labels, corner_data=np.zeros((len(F), 2)))


def run(*args):
    return subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True, timeout=120)


def read_ply_face_labels(path):
    """The `label` face property of an ASCII PLY the cut command wrote."""
    lines = Path(path).read_text().splitlines()
    end = lines.index("end_header")
    vertices = int(next(line.split()[2] for line in lines if line.startswith("element vertex")))
    return np.array([int(line.split()[4]) for line in lines[end + 1 + vertices:]])


def test_the_command_writes_a_labelled_mesh_and_parts(tmp_path):
    V, F = meshes.icosphere(3)
    labels = (V[F].mean(axis=1)[:, 2] > 0.3).astype(int)
    mesh = tmp_path / "sphere.off"
    mesh.write_text("OFF\n%d %d 0\n" % (len(V), len(F)) + "".join("%r %r %r\n" % tuple(p) for p in V)
                    + "".join("3 %d %d %d\n" % tuple(f) for f in F))
    (tmp_path / "in.seg").write_text("".join("%d\n" % x for x in labels))
    result = run("cut", mesh, "--labels", tmp_path / "in.seg", "--out-mesh", tmp_path / "cut.ply",
                 "--out-parts", tmp_path / "parts", "--criterion", "constriction", "--max-steps", "100")
    assert result.returncode == 0, result.stderr
    assert "2 segments" in result.stdout
    Vc, Fc = _segrefine.read_mesh(str(tmp_path / "cut.ply"))
    face_labels = read_ply_face_labels(tmp_path / "cut.ply")
    assert len(face_labels) == len(Fc) and set(face_labels) == {0, 1}
    total = meshes.face_areas(V, F).sum()
    assert abs(meshes.face_areas(Vc, Fc).sum() - total) <= 1e-12 * total
    part_area = 0
    for label in (0, 1):
        Vp, Fp = _segrefine.read_mesh(str(tmp_path / "parts" / ("segment_%d.ply" % label)))
        assert euler_characteristic(Vp, Fp) == 1  # each cap a disc
        assert np.isclose(meshes.face_areas(Vp, Fp).sum(), meshes.face_areas(Vc, Fc)[face_labels == label].sum(), rtol=1e-12)
        part_area += meshes.face_areas(Vp, Fp).sum()
    assert abs(part_area - total) <= 1e-12 * total
    # OBJ: one group per segment.
    assert run("cut", mesh, "--labels", tmp_path / "in.seg", "--out-mesh", tmp_path / "cut.obj",
               "--max-steps", "0").returncode == 0
    groups = [line.split()[1] for line in (tmp_path / "cut.obj").read_text().splitlines() if line.startswith("g ")]
    assert groups == ["segment_0", "segment_1"]


@pytest.mark.parametrize("args, fragment", [
    ([], "missing --labels"),
    (["--labels", "{seg}"], "missing --out-mesh"),
    (["--labels", "{seg}", "--out-mesh", "{tmp}/x.stl"], "x.stl: the mesh format comes from the extension"),
    (["--labels", "{tmp}/none.seg", "--out-mesh", "{tmp}/x.ply"], "none.seg"),
    (["--labels", "{seg}", "--out-mesh", "{tmp}/x.ply", "--criterion", "colour"], "--criterion"),
    (["--labels", "{seg}", "--out-mesh", "{tmp}/x.ply", "--snap-tolerance", "0.5"], "snap_tolerance"),
])
def test_the_command_refuses_bad_input_with_exit_code_2(tmp_path, args, fragment):
    V, F = meshes.icosphere(1)
    mesh = tmp_path / "m.off"
    mesh.write_text("OFF\n%d %d 0\n" % (len(V), len(F)) + "".join("%r %r %r\n" % tuple(p) for p in V)
                    + "".join("3 %d %d %d\n" % tuple(f) for f in F))
    (tmp_path / "in.seg").write_text("0\n" * len(F))
    result = run("cut", mesh, *[a.format(seg=tmp_path / "in.seg", tmp=tmp_path) for a in args])
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("segrefine cut: ")
    assert fragment in result.stderr
