"""The default refinement energy (boundary_search.h): boundaries find a crease on either side within their tube,
stay put where there is nothing to find, and the run ends stationary, not at the step cap."""
import numpy as np
import pytest

import _segrefine
from meshes import (bump_blob, capped_cylinder, fan_in_annulus, filleted_limb, icosphere, limb, mean_edge_length,
                    polyline_distance, revolution, subdivided)


@pytest.fixture(scope="module")
def limb_mesh():
    return limb()


def ring_labels(V, F, z):
    return (V[F].mean(axis=1)[:, 2] > z).astype(np.int32)


@pytest.mark.parametrize("side", [-1, 1])
@pytest.mark.parametrize("rings", [2, 4, 6])
def test_limb_boundary_finds_the_crease_from_either_side(limb_mesh, side, rings):
    V, F, crease, h = limb_mesh
    out = _segrefine.refine(V, F, ring_labels(V, F, crease + side * rings * h))
    report = out["report"]
    assert report["converged"], report["reason"]
    assert len(out["curves"]) == 1
    points = out["curves"][0]["points"]
    # Near the crease ring (r = 0.35) the distance along the surface is |z - crease| on the limb and about that on
    # the body (the sphere meets the ring at z = crease). Tolerance: half a profile edge.
    assert np.abs(points[:, 2] - crease).mean() < 0.5 * h
    assert report["energy_after"] < report["energy_before"]


@pytest.mark.parametrize("side", [-1, 1])
@pytest.mark.parametrize("jitter", [0.0, 1e-7])
def test_the_limb_at_twice_the_resolution_finds_its_crease(side, jitter):
    # The same shape and start, 4 of the finer profile edges off: the crease is found as on the coarse mesh, in
    # about as many steps (the automatic gamma follows the crease's curvature, which grows as 1/h), also with the
    # coordinates' noise of single-precision storage (Blender's), which makes the cylinder's vertices concave by a
    # hair.
    V, F, crease, h = limb(samples=520, around=192)
    V = V + jitter * np.random.default_rng(0).standard_normal(V.shape)
    out = _segrefine.refine(V, F, ring_labels(V, F, crease + side * 4 * h))
    report = out["report"]
    assert report["converged"], report["reason"]
    assert report["steps"] <= 1000
    points = np.vstack([c["points"] for c in out["curves"]])
    assert np.abs(points[:, 2] - crease).mean() < 0.5 * h


@pytest.mark.parametrize("side", [-1, 1])
@pytest.mark.parametrize("rings", [2, 4])
def test_a_rounded_crease_is_found_from_either_side_and_the_run_ends(side, rings):
    # A crease rounded by a fillet 15 edges of arc long: g is alike across a valley about 9 edges wide in z, so the
    # search and the flow must minimise one energy, or the flow drifts across the valley from the searched cut for
    # thousands of steps. Bound: a few times the steps of a sharp crease (120-200).
    V, F, (low, high), h = filleted_limb(0.2)
    out = _segrefine.refine(V, F, ring_labels(V, F, (low if side < 0 else high) + side * rings * h))
    report = out["report"]
    assert report["converged"], report["reason"]
    assert report["steps"] <= 2000
    assert len(out["curves"]) == 1
    z = out["curves"][0]["points"][:, 2]
    assert z.min() > low - 0.5 * h and z.max() < high + 0.5 * h


def test_a_longer_budget_changes_nothing(limb_mesh):
    V, F, crease, h = limb_mesh
    labels = ring_labels(V, F, crease - 4 * h)
    out = _segrefine.refine(V, F, labels)
    longer = _segrefine.refine(V, F, labels, max_steps=2 * out["report"]["steps"], convergence_tolerance=0)
    assert np.mean(out["face_labels"] != longer["face_labels"]) <= 0.005


def cylinder(around=96, rings=120, radius=0.5, length=3.0):
    """Closed cylinder (flat caps at z = 0 and z = length) as a surface of revolution."""
    cap = np.linspace(0, radius, 12)
    profile = np.vstack([np.column_stack([cap, np.zeros_like(cap)]),
                         np.column_stack([np.full(rings - 2, radius), np.linspace(0, length, rings)[1:-1]]),
                         np.column_stack([cap[::-1], np.full_like(cap, length)])])
    return revolution(profile, around), length / (rings - 1)


def test_ring_on_a_cylinder_stays_where_it_is():
    (V, F), h = cylinder()
    out = _segrefine.refine(V, F, ring_labels(V, F, 1.3), criterion="concavity")
    assert out["report"]["converged"]
    z = np.vstack([c["points"] for c in out["curves"]])[:, 2]
    assert np.abs(z - 1.3).max() < h, "within one ring"


def test_great_circle_of_a_sphere_stays_where_it_is():
    # The equator is the longest latitude, so any slide shortens it; the fidelity holds it (a latitude circle away
    # from the equator moves toward the pole until the length it saves no longer pays for the area, docs/design.md).
    V, F = icosphere(5)
    out = _segrefine.refine(V, F, ring_labels(V, F, 0.0))
    assert out["report"]["converged"]
    z = np.vstack([c["points"] for c in out["curves"]])[:, 2]
    assert np.abs(z).max() < mean_edge_length(V, F), "within one ring"


@pytest.mark.parametrize("z", [0.5, 0.7])
def test_a_cap_of_a_sphere_stays_where_it_is(z):
    # A latitude circle's geodesic curvature (0.58 at z = 0.5, 0.98 at 0.7) is below the fidelity's lambda (1.13 and
    # 1.46 for these caps), so the energy holds the cap. The icosphere's rings of edges around its valence-5 vertices
    # run along latitudes near the poles: a search measuring length along edges found those staircases cheaper and
    # moved the caps 11-14 edges toward the pole (docs/design.md, "Refinement energy").
    V, F = icosphere(5)
    out = _segrefine.refine(V, F, ring_labels(V, F, z))
    assert out["report"]["converged"]
    P = np.vstack([c["points"] for c in out["curves"]])
    latitude = np.arcsin(P[:, 2] / np.linalg.norm(P, axis=1))
    assert np.abs(latitude - np.arcsin(z)).max() < mean_edge_length(V, F), "within one ring"


def test_a_thin_band_vanishes_only_below_the_vanishing_depth():
    # A band 0.15 deep around a unit sphere's equator (4 mean edges, under 0.06 sqrt(4 pi) = 0.21): removing it
    # saves a whole circle of length for less area than the fidelity asks, so by default it vanishes. With
    # vanishing_depth=0 only segments within 3 mean edges may vanish: the band keeps a core and stays about as it was.
    V, F = icosphere(5)
    z = V[F].mean(axis=1)[:, 2]
    labels = np.where(z > 0.15, 0, np.where(z < -0.15, 2, 1)).astype(np.int32)
    default = _segrefine.refine(V, F, labels)
    assert default["report"]["converged"]
    assert [(e["kind"], e["label"]) for e in default["report"]["events"]] == [("vanished", 1)]
    assert 1 not in default["face_labels"]
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()
    assert default["report"]["search"]["vanishing_depth"] == pytest.approx(0.06 * np.sqrt(area), rel=1e-9)
    kept = _segrefine.refine(V, F, labels, vanishing_depth=0)
    assert kept["report"]["converged"] and kept["report"]["events"] == []
    assert np.count_nonzero(kept["face_labels"] == 1) == pytest.approx(np.count_nonzero(labels == 1), rel=0.1)


@pytest.mark.parametrize("level", [4, 5])
def test_a_segment_pinched_between_two_others_is_refined_by_the_search(level):
    # A cap (z > 0.5) inside a hemisphere tilted 25 degrees, the band between them 1-2 edges wide on one side: J
    # takes the band's thin side away, so segments 0 and 2 come to meet where the input had no boundary of theirs.
    # With moves only between labels the input put next to each other, over their own tube's input faces, the flow
    # must make that change by sliding the junctions: 2160 and 2440 steps, relabelling 5.4% and 2.2% of the area
    # after the search. Bound: the flow only polishes what the search found.
    V, F = icosphere(level)
    c = V[F].mean(axis=1)
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    tilt = np.radians(25)
    labels = np.where(c[:, 2] > 0.5, 2, np.where(c @ [np.sin(tilt), 0, np.cos(tilt)] > 0, 1, 0)).astype(np.int32)
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    searched = _segrefine.refine(V, F, labels, max_steps=0)["face_labels"]
    out = _segrefine.refine(V, F, labels)
    assert out["report"]["converged"]
    assert out["report"]["steps"] <= 1000
    assert area[searched != out["face_labels"]].sum() / area.sum() < 0.02
    assert sorted(tuple(c["segments"]) for c in out["curves"]) == [(0, 1), (0, 2), (1, 2)]


@pytest.mark.parametrize("n", [32, 64])
def test_a_core_that_wins_no_face_vanishes_and_the_run_ends(n):
    # A disc filled by a fan of long faces, under g = 1: it shrinks to its core, the fan's centre alone, which wins
    # no face. Left there, the loop around that vertex shrinks geometrically, 1160 and 1840 steps to a loop 0.02
    # long, with no segment 1 in the face labels and no event saying so. Bound: a few times the shrink's 120-160.
    V, F = fan_in_annulus(n)
    labels = (np.linalg.norm(V[F].mean(axis=1)[:, :2], axis=1) < 1).astype(np.int32)
    out = _segrefine.refine(V, F, labels, criterion="constriction")
    report = out["report"]
    assert report["converged"] and report["steps"] <= 600
    assert [(e["kind"], e["label"]) for e in report["events"]] == [("vanished", 1)]
    assert 1 not in out["face_labels"] and 1 not in out["vertex_labels"] and out["curves"] == []


def test_meridian_of_a_torus_stays_where_it_is():
    n_u, n_v, R, r = 120, 40, 1.0, 0.35
    u, v = np.meshgrid(2 * np.pi * np.arange(n_u) / n_u, 2 * np.pi * np.arange(n_v) / n_v, indexing="ij")
    V = np.column_stack([((R + r * np.cos(v)) * np.cos(u)).ravel(), ((R + r * np.cos(v)) * np.sin(u)).ravel(),
                         (r * np.sin(v)).ravel()])
    i, j = np.mgrid[0:n_u, 0:n_v]
    a = (i * n_v + j).ravel()
    b = (((i + 1) % n_u) * n_v + j).ravel()
    c = (i * n_v + (j + 1) % n_v).ravel()
    d = (((i + 1) % n_u) * n_v + (j + 1) % n_v).ravel()
    F = np.vstack([np.column_stack([a, b, d]), np.column_stack([a, d, c])]).astype(np.int32)
    angle = np.arctan2(V[F].mean(axis=1)[:, 1], V[F].mean(axis=1)[:, 0])
    labels = ((angle > 0.3) & (angle < 2.5)).astype(np.int32)  # two meridian loops bound segment 1
    out = _segrefine.refine(V, F, labels, criterion="constriction")
    assert out["report"]["converged"]
    step = 2 * np.pi / n_u
    for c in out["curves"]:
        theta = np.arctan2(c["points"][:, 1], c["points"][:, 0])
        target = 0.3 if abs(theta.mean() - 0.3) < abs(theta.mean() - 2.5) else 2.5
        assert np.abs(theta - target).max() < 1.5 * step, "within one ring of the start (and a half for the label)"


@pytest.mark.parametrize("start", [0.22, 0.45, -0.3])
def test_dumbbell_loop_settles_at_the_neck(start):
    # From 0.45 the neck lies beyond the search's tube (0.76 along the profile against a half-width of 0.48): the
    # flow, which may move any vertex outside the segments' cores under this criterion, takes the loop there.
    z = np.linspace(-1, 1, 161)
    r = np.sqrt(np.clip(1 - z ** 2, 0, None)) * (0.55 - 0.35 * np.cos(2 * np.pi * z))
    V, F = revolution(np.column_stack([r, z]), 96)  # small triangles at the poles
    out = _segrefine.refine(V, F, ring_labels(V, F, start), criterion="constriction")
    assert out["report"]["converged"], out["report"]["reason"]
    assert len(out["curves"]) == 1
    points = out["curves"][0]["points"]
    assert np.abs(points[:, 2]).max() < 2 / 160, "within one edge of the neck at z = 0"
    assert out["curves"][0]["length"] == pytest.approx(2 * np.pi * 0.2, rel=0.02)


@pytest.mark.parametrize("level, start, scheme", [(5, -0.3, "explicit"), (5, -0.3, "semi_implicit"),
                                                   (6, -0.6, "explicit")])
def test_region_shrinks_onto_a_colour_edge_and_stops(level, start, scheme):
    # Red above a wavy latitude, blue below; a region z > start shrunk by the balloon stops on the colour edge. The
    # explicit front oscillates about the narrow valley of g there: the run still ends stationary. On icosphere 6
    # from z > -0.6 the front travels 0.8 at |nu| dt ~ h^2 per step: more steps than the base cap, which the
    # automatic cap makes room for.
    V, F = icosphere(level)
    edge = lambda angle: 0.2 + 0.15 * np.sin(3 * angle)
    red = V[:, 2] > edge(np.arctan2(V[:, 1], V[:, 0]))
    colours = np.where(red[:, None], [0.9, 0.1, 0.1], [0.1, 0.3, 0.9])
    labels = np.where(V[F].mean(axis=1)[:, 2] > start, 0, -1).astype(np.int32)
    out = _segrefine.refine(V, F, labels, criterion="colour", vertex_colours=colours, balloon=-1.0, scheme=scheme)
    assert out["report"]["converged"], out["report"]["reason"]
    assert len(out["curves"]) == 1
    points = out["curves"][0]["points"]
    # Distance along the meridian to the colour edge (the unit sphere: the difference of latitudes).
    latitude = np.arcsin(np.clip(points[:, 2], -1, 1))
    distance = np.abs(latitude - np.arcsin(edge(np.arctan2(points[:, 1], points[:, 0]))))
    assert distance.mean() < 0.5 * mean_edge_length(V, F)


@pytest.mark.parametrize("start", [0.5, 0.62])
def test_two_resolutions_give_the_same_curve(start):
    # The bump blob at 20K and 80K faces, the same initial region (above a latitude of the unit sphere, below or at
    # the crease): both runs end stationary on the crease, within 1 coarse edge of each other.
    curves = []
    for level in (5, 6):
        V, F = bump_blob(level)
        unit = V / np.linalg.norm(V, axis=1, keepdims=True)
        out = _segrefine.refine(V, F, (unit[F].mean(axis=1)[:, 2] > start).astype(np.int32))
        assert out["report"]["converged"], out["report"]["reason"]
        assert len(out["curves"]) == 1
        curves.append((out["curves"][0], mean_edge_length(V, F)))
    (coarse, h), (fine, _) = curves
    assert polyline_distance(coarse["points"], fine["points"]).max() < h
    assert coarse["length"] == pytest.approx(fine["length"], rel=0.01)


def test_a_segment_that_wins_no_face_is_gone_from_every_output():
    # A cylinder's top cap, filled from one rim vertex and subdivided once: its faces are long and thin, so what
    # the flow leaves of it (the core the tube does not reach) is 19 vertices that win no face. The face labels,
    # the vertex labels, the curves and the events say the same of it.
    V, F = capped_cylinder()
    V, F, labels = subdivided(V, F, (V[F].mean(axis=1)[:, 2] > 0.999).astype(np.int32))
    out = _segrefine.refine(V, F, labels)
    assert out["report"]["converged"]
    in_faces = 1 in out["face_labels"]
    assert (1 in out["vertex_labels"]) == in_faces and bool(out["curves"]) == in_faces
    assert (("vanished", 1) in [(e["kind"], e["label"]) for e in out["report"]["events"]]) == (not in_faces)
