# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's logic without bpy: label and colour conversions, the refine call and the mapping of its results back
to the Blender mesh (polygons, vertices, local coordinates). The refine options are options.py's.

Everything here works on numpy arrays, so it is tested with plain pytest. mesh_input.py, label_input.py,
colour_input.py and outputs.py move data between bpy and these arrays; jobs.py calls `refine_mesh`.
"""
import time
from dataclasses import dataclass, field

import numpy as np

from . import native
from .options import validate_options


# Colours -----------------------------------------------------------------------------------------------------------

def srgb_from_linear(linear):
    """sRGB transfer function (IEC 61966-2-1) of scene-linear values, clipped to 0-1."""
    linear = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1.0 / 2.4) - 0.055)


def linear_from_srgb(srgb):
    srgb = np.clip(np.asarray(srgb, dtype=np.float64), 0.0, 1.0)
    return np.where(srgb <= 0.04045, srgb / 12.92, np.power((srgb + 0.055) / 1.055, 2.4))


def sample_image(pixels, uv):
    """Bilinear samples of `pixels` (h, w, c; row 0 at the bottom as Blender stores them) at `uv` (k, 2), repeating
    the image outside 0-1 as Blender's default image texture does. Returns (k, c) float64."""
    pixels = np.asarray(pixels, dtype=np.float64)
    height, width = pixels.shape[:2]
    uv = np.asarray(uv, dtype=np.float64)
    # Texel centres sit at (i + 0.5) / size.
    x = uv[:, 0] * width - 0.5
    y = uv[:, 1] * height - 0.5
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = (x - x0)[:, None]
    fy = (y - y0)[:, None]
    x0 = x0.astype(np.int64)
    y0 = y0.astype(np.int64)
    xa, xb = x0 % width, (x0 + 1) % width
    ya, yb = y0 % height, (y0 + 1) % height
    return ((1 - fx) * (1 - fy) * pixels[ya, xa] + fx * (1 - fy) * pixels[ya, xb]
            + (1 - fx) * fy * pixels[yb, xa] + fx * fy * pixels[yb, xb])


def labels_from_colours(face_colours, levels=8):
    """Face labels from face colours (m, 3, sRGB 0-1): faces whose colours fall in the same cell of a `levels`^3 grid
    share a label. Used when colour regions serve as the initial segmentation."""
    cells = np.clip(np.floor(np.asarray(face_colours) * levels), 0, levels - 1).astype(np.int64)
    keys = (cells[:, 0] * levels + cells[:, 1]) * levels + cells[:, 2]
    _, labels = np.unique(keys, return_inverse=True)
    return labels.astype(np.int32)


# Labels ------------------------------------------------------------------------------------------------------------

def face_labels_from_vertex_weights(weights, polygon_vertices, polygon_starts, threshold=0.5):
    """1 for polygons all of whose vertices have at least `threshold` weight, else 0 (a vertex group as a region,
    as Blender selects a face when all its vertices are selected)."""
    weights = np.asarray(weights, dtype=np.float64)
    if len(polygon_starts) == 0:
        return np.zeros(0, dtype=np.int32)
    lowest = np.minimum.reduceat(weights[polygon_vertices], polygon_starts)
    return (lowest >= threshold).astype(np.int32)


def compact_labels(labels):
    """(compact, values): labels renumbered 0..k-1 in increasing order of value, -1 (unlabelled) kept, and the
    original value of each compact label, so that outputs can use the user's own numbers."""
    labels = np.asarray(labels).astype(np.int64)
    values = np.unique(labels[labels >= 0])
    compact = np.full(labels.shape, -1, dtype=np.int32)
    mask = labels >= 0
    compact[mask] = np.searchsorted(values, labels[mask]).astype(np.int32)
    return compact, values


def check_segmentation(triangle_labels, options):
    """ValueError unless the labels give the flow something to refine."""
    labelled = triangle_labels[triangle_labels >= 0]
    if labelled.size == 0:
        raise ValueError("no face is labelled: the chosen segmentation source is empty on this mesh")
    if np.unique(labelled).size < 2 and labelled.size == triangle_labels.size:
        # One labelled region with the rest unlabelled (a curve region) has a boundary; one label everywhere has none.
        raise ValueError("the segmentation has a single segment: a boundary needs at least two (for a region, "
                         "select or assign only part of the mesh)")


def polygon_labels_from_triangles(triangle_labels, triangle_polygons, triangle_areas, polygon_count):
    """Per-polygon labels: for each polygon the label covering most of its area (ties: the smaller label)."""
    triangle_labels = np.asarray(triangle_labels, dtype=np.int64)
    result = np.full(polygon_count, -1, dtype=np.int32)
    if triangle_labels.size == 0:
        return result
    offset = triangle_labels.min()
    span = int(triangle_labels.max() - offset + 1)
    key = np.asarray(triangle_polygons, dtype=np.int64) * span + (triangle_labels - offset)
    area = np.bincount(key, weights=np.asarray(triangle_areas, dtype=np.float64) + 1e-300,
                       minlength=polygon_count * span).reshape(polygon_count, span)
    present = area.max(axis=1) > 0
    result[present] = (np.argmax(area[present], axis=1) + offset).astype(np.int32)
    return result


def boundary_length(V, F, triangle_labels):
    """Total length of the mesh edges between triangles of different labels (unlabelled, -1, counts as one)."""
    edges, triangle_edges = mesh_edges(F)
    sides = triangle_edges.ravel()
    labels = np.repeat(np.asarray(triangle_labels), 3)
    order = np.argsort(sides, kind="stable")
    sides, labels = sides[order], labels[order]
    shared = (sides[1:] == sides[:-1]) & (labels[1:] != labels[:-1])
    ends = edges[sides[1:][shared]]
    V = np.asarray(V, dtype=np.float64)
    return float(np.linalg.norm(V[ends[:, 0]] - V[ends[:, 1]], axis=1).sum())


def triangle_areas(V, F):
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


# Regions from closed polylines --------------------------------------------------------------------------------------

def mesh_edges(F):
    """(edges (e, 2) sorted vertex pairs, triangle_edges (m, 3) the edge index of each triangle side v[i] -> v[i+1])."""
    F = np.asarray(F, dtype=np.int64)
    sides = np.sort(np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    edges, inverse = np.unique(sides, axis=0, return_inverse=True)
    return edges, inverse.reshape(-1, 3)


def nearest_vertices(V, points, chunk=256):
    """Index of the vertex nearest to each point (brute force in chunks: polylines have few points)."""
    V = np.asarray(V, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    nearest = np.empty(len(points), dtype=np.int64)
    for start in range(0, len(points), chunk):
        block = points[start:start + chunk]
        nearest[start:start + chunk] = np.argmin(((block[:, None, :] - V[None, :, :]) ** 2).sum(axis=2), axis=1)
    return nearest


def shortest_edge_path(adjacency, V, source, target):
    """Vertices of a shortest path along mesh edges from `source` to `target` (Dijkstra, stops at the target)."""
    import heapq
    if source == target:
        return [source]
    distance = {source: 0.0}
    previous = {}
    heap = [(0.0, source)]
    while heap:
        d, vertex = heapq.heappop(heap)
        if vertex == target:
            break
        if d > distance[vertex]:
            continue
        for other in adjacency[vertex]:
            candidate = d + float(np.linalg.norm(V[other] - V[vertex]))
            if candidate < distance.get(other, np.inf):
                distance[other] = candidate
                previous[other] = vertex
                heapq.heappush(heap, (candidate, other))
    if target not in distance:
        raise ValueError("the polyline joins parts of the mesh that no edge path connects")
    path = [target]
    while path[-1] != source:
        path.append(previous[path[-1]])
    return path[::-1]


def face_components(triangle_edges, cut, triangle_count):
    """Connected components of triangles that share an edge not in `cut` (bool per edge): (m,) component ids."""
    parent = np.arange(triangle_count)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    owners = np.repeat(np.arange(triangle_count), 3)
    order = np.argsort(triangle_edges.ravel(), kind="stable")
    edge_ids = triangle_edges.ravel()[order]
    owners = owners[order]
    same = (edge_ids[1:] == edge_ids[:-1]) & ~cut[edge_ids[1:]]
    for a, b in zip(owners[:-1][same].tolist(), owners[1:][same].tolist()):
        root_a, root_b = find(a), find(b)
        if root_a != root_b:
            parent[max(root_a, root_b)] = min(root_a, root_b)
    return np.array([find(i) for i in range(triangle_count)])


def region_from_polyline(V, F, points):
    """Per-triangle labels of the region a closed polyline encloses on the mesh (V, F): 0 inside, -1 outside.

    Each point (on or near the surface; the loop closes from the last point to the first) snaps to its nearest
    vertex; consecutive vertices are joined by shortest edge paths; the region is the smaller-area side of the
    resulting closed edge loop (a flood fill of triangles that cross no loop edge). A loop that crosses itself may cut
    the surface into more than two parts: all but the largest part that it borders are inside. ValueError for fewer
    than 3 points (or distinct vertices), or a loop that does not separate the surface (e.g. around a torus's tube).
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) < 3:
        raise ValueError("a closed polyline needs at least 3 points, not %d" % len(points))
    if not np.isfinite(points).all():
        raise ValueError("the polyline has non-finite points")
    snapped = nearest_vertices(V, points)
    keep = snapped != np.roll(snapped, 1)
    snapped = snapped[keep] if keep.any() else snapped[:1]
    if len(np.unique(snapped)) < 3:
        raise ValueError("the polyline snaps to fewer than 3 distinct vertices: draw it larger than the mesh's edges")
    edges, triangle_edges = mesh_edges(F)
    adjacency = [[] for _ in range(len(V))]
    for a, b in edges.tolist():
        adjacency[a].append(b)
        adjacency[b].append(a)
    loop = []
    for source, target in zip(snapped.tolist(), np.roll(snapped, -1).tolist()):
        loop.extend(shortest_edge_path(adjacency, V, source, target)[:-1])
    loop = np.asarray(loop + loop[:1], dtype=np.int64)
    pairs = np.sort(np.stack([loop[:-1], loop[1:]], axis=1), axis=1)
    cut = np.zeros(len(edges), dtype=bool)
    cut[np.searchsorted(edges[:, 0] * len(V) + edges[:, 1], pairs[:, 0] * len(V) + pairs[:, 1])] = True
    components = face_components(triangle_edges, cut, len(F))
    bordering = np.unique(components[cut[triangle_edges].any(axis=1)])
    if len(bordering) < 2:
        raise ValueError("the polyline does not separate the surface (its loop has the same faces on both sides)")
    areas = np.bincount(components, weights=triangle_areas(V, F), minlength=len(F))
    largest = bordering[np.argmax(areas[bordering])]
    inside = np.isin(components, bordering) & (components != largest)
    return np.where(inside, 0, -1).astype(np.int32)


# The refine call ---------------------------------------------------------------------------------------------------

@dataclass
class MeshArrays:
    """A mesh as the core sees it: V (n, 3) float64 in object space, F (m, 3) int32 triangles, and for each triangle
    its polygon and its three loops (corners) in the Blender mesh. `source` says which Blender mesh it is ("base":
    obj.data, "evaluated": modifiers applied); `base_topology` is False when modifiers changed the topology, so that
    its vertices and polygons are not those of obj.data."""
    V: np.ndarray
    F: np.ndarray
    triangle_polygons: np.ndarray
    triangle_loops: np.ndarray
    polygon_count: int
    source: str = "base"
    base_topology: bool = True
    modifiers: tuple = ()


@dataclass
class RefineResult:
    """What the outputs are built from: everything in the Blender mesh's terms."""
    polygon_labels: np.ndarray          # int32 (polygons,), the user's label values
    vertex_labels: np.ndarray           # int32 (n,), the user's label values, -1 where none
    curves: list                        # list of dicts as returned by the core (points in object space)
    report: dict
    label_values: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))


def _check_result(result, vertex_count, triangle_count):
    for key in ("face_labels", "vertex_labels", "curves", "report"):
        if key not in result:
            raise RuntimeError("segrefine: the core's result lacks %r" % key)
    face_labels = np.asarray(result["face_labels"], dtype=np.int32)
    vertex_labels = np.asarray(result["vertex_labels"], dtype=np.int32)
    if face_labels.shape != (triangle_count,) or vertex_labels.shape != (vertex_count,):
        raise RuntimeError("segrefine: the core returned labels of shapes %s, %s for a mesh of %d vertices and %d "
                           "triangles" % (face_labels.shape, vertex_labels.shape, vertex_count, triangle_count))
    return face_labels, vertex_labels


def clean_curves(curves):
    """Curves as float64 arrays, without repeated closing points or curves of fewer than two points."""
    cleaned = []
    for curve in curves:
        points = np.asarray(curve["points"], dtype=np.float64).reshape(-1, 3)
        closed = bool(curve.get("closed", False))
        if closed and len(points) > 2 and np.allclose(points[0], points[-1]):
            points = points[:-1]
        if len(points) < 2:
            continue
        cleaned.append(dict(curve, points=points, closed=closed))
    return cleaned


def refine_mesh(mesh, polygon_labels, options=None, vertex_colours=None, corner_colours=None, progress=None):
    """Run the core's refine on `mesh` (MeshArrays) from per-polygon labels (any int values, -1 = unlabelled).

    `vertex_colours` (n, 3) or `corner_colours` (m, 3, 3) are sRGB 0-1; `progress(fraction, curves)` may return False
    to cancel (the core then raises its Cancelled). Returns a RefineResult in the user's label values.
    """
    options = validate_options(options)
    polygon_labels = np.asarray(polygon_labels)
    if polygon_labels.shape != (mesh.polygon_count,):
        raise ValueError("expected one label per polygon (%d), got shape %s" % (mesh.polygon_count,
                                                                                 polygon_labels.shape))
    compact, values = compact_labels(polygon_labels)
    triangle_labels = np.ascontiguousarray(compact[mesh.triangle_polygons], dtype=np.int32)
    check_segmentation(triangle_labels, options)
    if options["criterion"] == "colour" and vertex_colours is None and corner_colours is None:
        raise ValueError("the colour criterion needs colours: choose a colour attribute or an image texture")
    refine = native.require("refine")
    kwargs = dict(options)
    if options["criterion"] == "colour":
        if vertex_colours is not None:
            kwargs["vertex_colours"] = np.ascontiguousarray(vertex_colours, dtype=np.float64)
        if corner_colours is not None:
            kwargs["corner_colours"] = np.ascontiguousarray(corner_colours, dtype=np.float64)
    if progress is not None:
        kwargs["progress"] = progress
    length_before = boundary_length(mesh.V, mesh.F, triangle_labels)
    start = time.perf_counter()
    result = refine(np.ascontiguousarray(mesh.V, dtype=np.float64), np.ascontiguousarray(mesh.F, dtype=np.int32),
                    triangle_labels, **kwargs)
    face_labels, vertex_labels = _check_result(result, len(mesh.V), len(mesh.F))
    polygon_result = polygon_labels_from_triangles(face_labels, mesh.triangle_polygons,
                                                   triangle_areas(mesh.V, mesh.F), mesh.polygon_count)
    report = dict(result["report"])
    report["wall_seconds"] = time.perf_counter() - start
    report["boundary_length_before"] = length_before
    # The core names segments by their compact index: the report speaks in the user's label values.
    report["events"] = [dict(e, label=int(values[e["label"]]) if 0 <= e["label"] < values.size else e["label"])
                        for e in report.get("events", [])]
    return RefineResult(polygon_labels=user_values(polygon_result, values),
                        vertex_labels=user_values(vertex_labels, values),
                        curves=clean_curves(result["curves"]), report=report, label_values=values)


def user_values(compact, values):
    """Compact labels back to the user's values (labels the core invented beyond them get fresh numbers)."""
    compact = np.asarray(compact, dtype=np.int64)
    out = np.full(compact.shape, -1, dtype=np.int32)
    if values.size == 0:
        return out
    known = (compact >= 0) & (compact < values.size)
    out[known] = values[compact[known]]
    extra = compact >= values.size
    out[extra] = (values.max() + 1 + compact[extra] - values.size).astype(np.int32)
    return out
