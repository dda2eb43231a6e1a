"""Meshes too coarse for their segments (a cube's sides, a cylinder's cap filled from its rim): the core refines
them on its working mesh (long edges split, the same surface) and answers in the input mesh's terms."""
import numpy as np

import _segrefine
from meshes import capped_cylinder, cube, face_areas, icosphere


def check_input_terms(V, F, out):
    """Outputs sized for the input mesh, curve points in its faces and on its edges, at their coordinates."""
    assert out["face_labels"].shape == (len(F),) and out["vertex_labels"].shape == (len(V),)
    assert out["indicator"].shape == (len(V),)
    for c in out["curves"]:
        assert (c["faces"] >= 0).all() and (c["faces"] < len(F)).all()
        at = (c["barycentric"][:, :, None] * V[F[c["faces"]]]).sum(axis=1)
        assert np.abs(at - c["points"]).max() < 1e-9, "each point at its barycentric coordinates in its input face"


def test_a_cubes_sides_are_kept_and_cut():
    V, F, sides = cube()
    out = _segrefine.refine(V, F, sides)
    report = out["report"]
    assert report["converged"] and report["events"] == [] and report["working_faces"] > 100 * len(F)
    assert (out["face_labels"] == sides).all()
    assert len(out["curves"]) == 12, "one curve per edge of the cube, between its corners' junctions"
    check_input_terms(V, F, out)
    points = np.vstack([c["points"] for c in out["curves"]])
    assert np.abs(np.abs(points).max(axis=1) - 1).max() < 1e-9, "on the cube's surface"
    cut = _segrefine.cut(V, F, out["curves"], out["vertex_labels"])
    area = face_areas(cut["V"], cut["F"])
    assert abs(area.sum() - 24) < 1e-9
    share = np.array([area[cut["face_labels"] == k].sum() for k in range(6)])
    assert (np.abs(share - 4) < 0.6).all(), share  # each side's part within 15% of its area


def test_a_cylinders_cap_filled_from_its_rim_is_kept():
    V, F = capped_cylinder()
    cap = (V[F].mean(axis=1)[:, 2] > 0.999).astype(np.int32)
    out = _segrefine.refine(V, F, cap)
    assert out["report"]["converged"] and out["report"]["events"] == []
    check_input_terms(V, F, out)
    area = face_areas(V, F)
    assert abs(area[out["face_labels"] == 1].sum() / area[cap == 1].sum() - 1) < 0.03
    (curve,) = out["curves"]
    assert curve["closed"] and np.abs(curve["points"][:, 2] - 1).max() < 1e-9, "on the cap, next to its rim"
    assert np.linalg.norm(curve["points"][:, :2], axis=1).min() > 0.9


def test_per_vertex_inputs_and_progress_are_in_the_input_mesh_terms():
    V, F, sides = cube()
    colours = np.where(V[:, 2:] > 0, [[0.9, 0.1, 0.1]], [[0.1, 0.1, 0.9]])
    faces_seen = []
    progress = lambda fraction, curves: faces_seen.extend(int(c["faces"].max()) for c in curves) or True  # noqa: E731
    out = _segrefine.refine(V, F, sides, criterion="colour", vertex_colours=colours, progress=progress)
    check_input_terms(V, F, out)
    assert faces_seen and max(faces_seen) < len(F)
    out = _segrefine.refine(V, F, sides, criterion="custom", indicator=np.full(len(V), 0.5))
    check_input_terms(V, F, out)


def test_a_mesh_fine_enough_is_refined_as_it_is():
    V, F = icosphere(4)
    out = _segrefine.refine(V, F, (V[F].mean(axis=1)[:, 2] > 0.5).astype(np.int32))
    assert out["report"]["working_faces"] == len(F)
