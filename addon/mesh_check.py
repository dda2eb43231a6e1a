# SPDX-License-Identifier: GPL-3.0-or-later
"""Meshes as Blender users make them, made ready for the core or refused in Blender's terms (no bpy here).

The core needs a manifold triangle mesh without zero-area triangles or unused vertices. Blender meshes have polygons,
loose vertices, n-gons left by Dissolve (with vertices on a line, concave, or with two corners that another polygon
joins by an edge) and sometimes real non-manifold edges. `repair_triangulation` re-triangulates the polygons whose
triangulation alone is the problem (a zero-area triangle inside a polygon that has an area, a diagonal that
duplicates an edge of the mesh) and refuses the rest with a `MeshError` that names Blender polygon, edge and vertex
indices and the menu entry that fixes them. Loose vertices are not a problem: `pipeline.core_mesh` leaves them out.
"""
import numpy as np

# A triangle or polygon is of zero area below this fraction of the squared bounding-box diagonal (the core refuses
# below 1e-14 of it; the margin keeps near-degenerate slivers away from the core's test).
AREA_FLOOR = 1e-12


class MeshError(ValueError):
    """A mesh the core cannot refine, with the Blender elements to blame (for Select Problems)."""

    def __init__(self, message, polygons=(), edges=(), vertices=()):
        super().__init__(message)
        self.polygons = sorted(int(i) for i in polygons)
        self.edges = sorted(int(i) for i in edges)
        self.vertices = sorted(int(i) for i in vertices)


def _listed(indices, limit=8):
    indices = sorted(int(i) for i in indices)
    text = ", ".join(str(i) for i in indices[:limit])
    return text + (" and %d more" % (len(indices) - limit) if len(indices) > limit else "")


def _plural(count, word):
    if count == 1:
        return "1 " + word
    return "%d %s" % (count, "vertices" if word == "vertex" else word + "s")


def area_floor(V):
    extent = V.max(axis=0) - V.min(axis=0) if len(V) else np.zeros(3)
    return AREA_FLOOR * float(extent @ extent)


def triangle_areas(V, F):
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def _edge_keys(F, vertex_count):
    """(3m,) keys of the triangle sides v[k] -> v[k+1] as unordered vertex pairs."""
    a = F.astype(np.int64).ravel()
    b = np.roll(F, -1, axis=1).astype(np.int64).ravel()
    return np.minimum(a, b) * vertex_count + np.maximum(a, b)


def _polygon_side_keys(loop_vertices, loop_starts, vertex_count):
    """(loops,) keys of each polygon side (loop i -> the polygon's next loop) and the polygon of each."""
    totals = np.diff(np.append(loop_starts, len(loop_vertices)))
    polygon_of_loop = np.repeat(np.arange(len(loop_starts)), totals)
    next_loop = np.arange(len(loop_vertices)) + 1
    last = loop_starts + totals - 1
    next_loop[last] = loop_starts
    a = loop_vertices.astype(np.int64)
    b = loop_vertices[next_loop].astype(np.int64)
    return np.minimum(a, b) * vertex_count + np.maximum(a, b), polygon_of_loop


def ear_clip(points, forbidden, floor):
    """Triangles (local corner triples, in the polygon's order) of a polygon with corners `points` (k, 3), or None.

    Ear clipping in the polygon's plane (Newell normal): an ear is a strictly convex corner whose triangle has more
    than `floor` area, contains no other corner, and whose new diagonal (a pair of local indices) is not
    `forbidden(i, j)`. Among the ears the best-shaped one (largest smallest angle) is cut first."""
    k = len(points)
    normal = np.zeros(3)
    for i in range(k):
        p, q = points[i], points[(i + 1) % k]
        normal += np.array([(p[1] - q[1]) * (p[2] + q[2]), (p[2] - q[2]) * (p[0] + q[0]),
                            (p[0] - q[0]) * (p[1] + q[1])])
    length = np.linalg.norm(normal)
    if length == 0.0:
        return None
    normal /= length
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    flat = np.stack([points @ u, points @ v], axis=1)
    remaining = np.arange(k)
    triangles = []

    def cross(a, b, c):  # twice the signed area of (a, b, c) in the plane; index arrays broadcast
        return ((flat[b, 0] - flat[a, 0]) * (flat[c, 1] - flat[a, 1])
                - (flat[b, 1] - flat[a, 1]) * (flat[c, 0] - flat[a, 0]))

    def smallest_angles(a, b, c):
        smallest = np.full(len(a), np.pi)
        for x, y, z in ((a, b, c), (b, c, a), (c, a, b)):
            e1, e2 = points[y] - points[x], points[z] - points[x]
            cosine = np.einsum("ij,ij->i", e1, e2) / (np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1))
            smallest = np.minimum(smallest, np.arccos(np.clip(cosine, -1.0, 1.0)))
        return smallest

    while len(remaining) > 3:
        a, b, c = np.roll(remaining, 1), remaining, np.roll(remaining, -1)
        convex = (cross(a, b, c) > 0.0) & (triangle_areas(points, np.stack([a, b, c], axis=1)) > floor)
        candidates = np.flatnonzero(convex)
        candidates = candidates[np.argsort(-smallest_angles(a[candidates], b[candidates], c[candidates]),
                                           kind="stable")]
        chosen = None
        for position in candidates.tolist():
            ear = int(a[position]), int(b[position]), int(c[position])
            if forbidden(ear[0], ear[2]):
                continue
            others = remaining[(remaining != ear[0]) & (remaining != ear[1]) & (remaining != ear[2])]
            inside = ((cross(ear[0], ear[1], others) >= 0.0) & (cross(ear[1], ear[2], others) >= 0.0)
                      & (cross(ear[2], ear[0], others) >= 0.0))
            if not inside.any():
                chosen = ear
                remaining = np.delete(remaining, position)
                break
        if chosen is None:
            return None
        triangles.append(chosen)
    last = tuple(int(i) for i in remaining)
    if triangle_areas(points, np.array([last]))[0] <= floor:
        return None
    triangles.append(last)
    return triangles


def repair_triangulation(V, F, triangle_polygons, triangle_loops, loop_vertices, loop_starts, edges):
    """(F, triangle_loops) re-triangulated where the triangulation alone keeps the core from refining the mesh;
    raises MeshError naming the polygons, edges or vertices when the mesh itself is the problem.

    V (n, 3), F (m, 3), triangle_polygons (m,), triangle_loops (m, 3) as from loop_triangles; loop_vertices (loops,),
    loop_starts (polygons,) and edges (e, 2) as in the Blender mesh. Problems, in the order they are looked for:
    zero-area polygons, polygons that no triangulation makes valid, edges of more than two polygons, and vertices
    where separate fans of faces meet."""
    V = np.asarray(V, dtype=np.float64)
    F = np.array(F, dtype=np.int32)
    triangle_loops = np.array(triangle_loops, dtype=np.int32)
    triangle_polygons = np.asarray(triangle_polygons, dtype=np.int64)
    loop_vertices = np.asarray(loop_vertices, dtype=np.int64)
    loop_starts = np.asarray(loop_starts, dtype=np.int64)
    n = len(V)
    polygon_count = len(loop_starts)
    floor = area_floor(V[np.unique(F)]) if len(F) else 0.0
    areas = triangle_areas(V, F)
    polygon_areas = np.bincount(triangle_polygons, weights=areas, minlength=polygon_count)
    flat = np.flatnonzero(polygon_areas <= floor)
    if flat.size:
        raise MeshError("%s of zero area (polygon %s): collapsed, or with every corner on one line; remove them "
                        "with Mesh > Clean Up > Degenerate Dissolve" % (_plural(flat.size, "polygon"), _listed(flat)),
                        polygons=flat)
    sides, side_polygon = _polygon_side_keys(loop_vertices, loop_starts, n)
    triangle_keys = _edge_keys(F, n).reshape(-1, 3)
    # A triangle side that is no side of its own polygon is a diagonal of the triangulation.
    polygon_sides_of = triangle_polygons.repeat(3)
    is_diagonal = ~np.isin(polygon_sides_of * (n * n) + triangle_keys.ravel(), side_polygon * (n * n) + sides)
    key_values, key_counts = np.unique(triangle_keys.ravel(), return_counts=True)
    crowded = set(key_values[key_counts > 2].tolist())
    side_keys = set(sides.tolist())
    suspects = set()
    for slot in np.flatnonzero(is_diagonal).tolist():
        key = int(triangle_keys.ravel()[slot])
        if key in crowded or key in side_keys:  # the diagonal doubles an edge of the mesh
            suspects.add(int(polygon_sides_of[slot]))
    suspects.update(np.unique(triangle_polygons[areas <= floor]).tolist())
    failed = []
    if suspects:
        order = np.argsort(triangle_polygons, kind="stable")
        first = np.searchsorted(triangle_polygons[order], np.arange(polygon_count + 1))
        used = {}
        for key in triangle_keys.ravel().tolist():
            used[key] = used.get(key, 0) + 1
        for polygon in sorted(suspects):
            rows = order[first[polygon]:first[polygon + 1]]
            start = loop_starts[polygon]
            total = (loop_starts[polygon + 1] if polygon + 1 < polygon_count else len(loop_vertices)) - start
            corners = loop_vertices[start:start + total]
            for key in triangle_keys[rows].ravel().tolist():  # this polygon's triangles leave the count
                used[key] -= 1

            def forbidden(i, j, corners=corners):
                a, b = int(corners[i]), int(corners[j])
                return used.get(min(a, b) * n + max(a, b), 0) > 0 or min(a, b) * n + max(a, b) in side_keys

            triangles = ear_clip(V[corners], forbidden, floor) if len(rows) == total - 2 else None
            if triangles is None:
                failed.append(polygon)
                for key in triangle_keys[rows].ravel().tolist():
                    used[key] += 1
                continue
            local = np.array(triangles, dtype=np.int64)
            F[rows] = corners[local]
            triangle_loops[rows] = (start + local).astype(np.int32)
            triangle_keys[rows] = _edge_keys(F[rows], n).reshape(-1, 3)
            for key in triangle_keys[rows].ravel().tolist():
                used[key] = used.get(key, 0) + 1
    if failed:
        raise MeshError("%s (%s) cannot be split into triangles without a zero-area triangle or an edge that "
                        "another polygon already has (an n-gon left by Dissolve?): split it with Mesh > Clean Up > "
                        "Split Non-Planar Faces, or Face > Triangulate Faces on it"
                        % (_plural(len(failed), "polygon"), _listed(failed)), polygons=failed)
    check_manifold(F, triangle_polygons, edges, n)
    return F, triangle_loops


def connected_groups(count, links):
    """(count,) the smallest member of each element's connected component under `links` (k, 2): roots hooked under
    smaller roots, then pointer jumping, a few rounds (logarithmic in the component size) of whole-array steps."""
    group = np.arange(count)
    while True:
        while True:  # pointer jumping: every element points at its root
            jumped = group[group]
            if (jumped == group).all():
                break
            group = jumped
        first, second = group[links[:, 0]], group[links[:, 1]]
        differ = first != second
        if not differ.any():
            return group
        low, high = np.minimum(first[differ], second[differ]), np.maximum(first[differ], second[differ])
        hooked = group.copy()
        hooked[high] = low  # one of the smaller roots wins where several compete: enough to make progress
        group = np.minimum(group, hooked)


def check_manifold(F, triangle_polygons, edges, vertex_count):
    """MeshError for edges of more than two polygons and for vertices where separate fans of faces meet."""
    n = vertex_count
    keys = _edge_keys(F, n)
    owner = np.repeat(np.arange(len(F)), 3)
    key_values, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    if (counts > 2).any():
        edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
        edge_keys = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
        bad_keys = key_values[counts > 2]
        bad_edges = np.flatnonzero(np.isin(edge_keys, bad_keys))
        polygons = np.unique(triangle_polygons[owner[np.isin(keys, bad_keys)]])
        vertices = np.unique(np.stack([bad_keys // n, bad_keys % n], axis=1))
        raise MeshError("%s of more than two faces (edge %s, between vertices %s; polygons %s): separate or delete "
                        "the extra faces (Select > Select All by Trait > Non Manifold finds them)"
                        % (_plural(len(bad_edges), "edge"), _listed(bad_edges), _listed(vertices), _listed(polygons)),
                        polygons=polygons, edges=bad_edges, vertices=vertices)
    # Corners of one vertex join when their triangles share an edge at that vertex; more than one group = a fan each.
    corner_vertex = F.astype(np.int64).ravel()
    corner_of_slot_start = np.arange(3 * len(F))
    corner_of_slot_end = owner * 3 + (np.arange(3 * len(F)) % 3 + 1) % 3
    slot_order = np.argsort(inverse, kind="stable")
    pair_first = slot_order[:-1][inverse[slot_order][:-1] == inverse[slot_order][1:]]
    pair_second = slot_order[1:][inverse[slot_order][:-1] == inverse[slot_order][1:]]
    links = []
    for corner_a in (corner_of_slot_start[pair_first], corner_of_slot_end[pair_first]):
        for corner_b in (corner_of_slot_start[pair_second], corner_of_slot_end[pair_second]):
            same = corner_vertex[corner_a] == corner_vertex[corner_b]
            links.append(np.stack([corner_a[same], corner_b[same]], axis=1))
    links = np.concatenate(links)
    group = connected_groups(3 * len(F), links)
    fan_keys = np.unique(corner_vertex * (3 * len(F)) + group)
    fans = np.bincount(fan_keys // (3 * len(F)), minlength=n)
    pinched = np.flatnonzero(fans > 1)
    if pinched.size:
        polygons = np.unique(triangle_polygons[owner[np.isin(corner_vertex, pinched)]])
        raise MeshError("%s where separate fans of faces meet (vertex %s): split them apart with Mesh > Split > "
                        "Faces by Edges or Vertex > Rip, or merge the parts (Select > Select All by Trait > Non "
                        "Manifold finds them)" % (_plural(pinched.size, "vertex"), _listed(pinched)),
                        polygons=polygons, vertices=pinched)


# The mesh the core refines: world-space metric, loose vertices left out ------------------------------------------

def metric_matrix(matrix_world):
    """The 3x3 map from object space into the space the core refines in: the object's world transform without its
    translation (lengths and angles as the user sees them, so a non-uniform scale does not bend the result), negated
    when the transform mirrors, which keeps the faces' orientation (outside stays outside) and every length."""
    linear = np.asarray(matrix_world, dtype=np.float64)[:3, :3]
    determinant = np.linalg.det(linear)
    scale = max(np.abs(linear).max(), 1e-300)
    if not np.isfinite(determinant) or abs(determinant) <= 1e-12 * scale ** 3:
        raise ValueError("the object's scale is zero along some axis: its surface has no area in world space (set "
                         "the scale, or apply it with Object > Apply > Scale)")
    return -linear if determinant < 0 else linear


class CoreMesh:
    """A MeshArrays moved into the core's terms: used vertices only (renumbered), positions in the metric space.

    `mesh` is the MeshArrays for the core; `used` (k,) the original vertex of each of its vertices; `linear` the 3x3
    map from object space (points p -> linear @ p)."""

    def __init__(self, mesh, linear=None):
        from . import pipeline
        linear = np.eye(3) if linear is None else np.asarray(linear, dtype=np.float64)
        self.linear = linear
        self.inverse = np.linalg.inv(linear)
        self.vertex_count = len(mesh.V)
        self.used = np.unique(np.asarray(mesh.F, dtype=np.int64))
        renumber = np.full(self.vertex_count, -1, dtype=np.int64)
        renumber[self.used] = np.arange(len(self.used))
        self.mesh = pipeline.MeshArrays(
            V=np.ascontiguousarray(np.asarray(mesh.V, dtype=np.float64)[self.used] @ linear.T),
            F=np.ascontiguousarray(renumber[mesh.F], dtype=np.int32), triangle_polygons=mesh.triangle_polygons,
            triangle_loops=mesh.triangle_loops, polygon_count=mesh.polygon_count, source=mesh.source,
            base_topology=mesh.base_topology, modifiers=mesh.modifiers)

    def vertex_values(self, values):
        """Per-vertex data (n, ...) of the original mesh restricted to the core's vertices."""
        return None if values is None else np.ascontiguousarray(np.asarray(values)[self.used])

    def object_points(self, points):
        return np.asarray(points, dtype=np.float64).reshape(-1, 3) @ self.inverse.T

    def object_curves(self, curves):
        """Curves (dicts with "points", or point arrays) with their points back in object space."""
        moved = []
        for curve in curves:
            if isinstance(curve, dict):
                moved.append(dict(curve, points=self.object_points(curve["points"])))
            else:
                moved.append(self.object_points(curve))
        return moved

    def object_result(self, result):
        """A RefineResult of the core's mesh in the original mesh's terms: vertex labels for every vertex (-1 on
        loose ones), curves in object space."""
        vertex_labels = np.full(self.vertex_count, -1, dtype=np.int32)
        vertex_labels[self.used] = result.vertex_labels
        result.vertex_labels = vertex_labels
        result.curves = self.object_curves(result.curves)
        loose = self.vertex_count - len(self.used)
        if loose:
            result.report["loose_vertices"] = loose
        return result

    def core_message(self, message):
        """A core error naming its vertices and triangles, in Blender's vertices and polygons."""
        import re

        def vertex(match):
            index = int(match.group(2))
            return match.group(1) + (str(int(self.used[index])) if 0 <= index < len(self.used) else str(index))

        def face(match):
            index = int(match.group(2))
            polygons = self.mesh.triangle_polygons
            if 0 <= index < len(polygons):
                return "%striangle %d of polygon %d" % (match.group(1), index, int(polygons[index]))
            return match.group(0)

        message = re.sub(r"(vertex )(\d+)", vertex, message)
        return re.sub(r"(^|\W)face (\d+)", face, message)
