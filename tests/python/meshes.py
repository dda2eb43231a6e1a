"""Small numpy mesh generators shared by the Python tests and the benchmarks (V float64 (n,3), F int32 (m,3))."""
import numpy as np


def grid(nx, ny=None, rng=None):
    """Regular grid on [0,1]^2 (z = 0). Every quad is split along the same diagonal (interior valence 6) or, with
    an rng, along a random one (valences 4 to 8, exercising the 2-ring fallback)."""
    ny = nx if ny is None else ny
    x, y = np.meshgrid(np.linspace(0, 1, nx + 1), np.linspace(0, 1, ny + 1))
    V = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    j, i = np.mgrid[0:ny, 0:nx]
    a = (j * (nx + 1) + i).ravel()
    b, c = a + 1, a + nx + 1
    d = c + 1
    flip = np.zeros(a.size, bool) if rng is None else rng.random(a.size) < 0.5
    first = np.where(flip[:, None], np.column_stack([a, b, c]), np.column_stack([a, b, d]))
    second = np.where(flip[:, None], np.column_stack([b, d, c]), np.column_stack([a, d, c]))
    return V, np.vstack([first, second]).astype(np.int32)


def irregular_grid(n, rng, jitter=0.3, warp=1.5):
    """Unstructured, non-uniform triangulation of [0,1]^2: random diagonals, interior vertices jittered by up to
    `jitter` of the spacing, then coordinates warped by t -> t^warp (spacing shrinks towards x = 0 and y = 0).
    Jittering before the monotone warp cannot fold a triangle; boundary vertices stay on the square's edges."""
    V, F = grid(n, rng=rng)
    interior = np.all((V[:, :2] > 0) & (V[:, :2] < 1), axis=1)
    V[interior, :2] += jitter / n * rng.uniform(-1, 1, (interior.sum(), 2))
    V[:, :2] **= warp
    return V, F


def icosphere(level, radius=1.0):
    """Icosphere with outward winding (positive signed volume)."""
    t = (1 + 5 ** 0.5) / 2
    V = [np.array(p, float) for p in [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                                      (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]]
    V = [p / np.linalg.norm(p) for p in V]
    F = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    V = np.array(V)
    for _ in range(level):
        edges = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        inverse = inverse.ravel()
        mid = V[unique[:, 0]] + V[unique[:, 1]]
        V = np.vstack([V, mid / np.linalg.norm(mid, axis=1, keepdims=True)])
        m = len(F)
        ab, bc, ca = (len(V) - len(unique) + inverse[k * m:(k + 1) * m] for k in range(3))
        F = np.vstack([np.column_stack([F[:, 0], ab, ca]), np.column_stack([F[:, 1], bc, ab]),
                       np.column_stack([F[:, 2], ca, bc]), np.column_stack([ab, bc, ca])])
    return radius * V, F.astype(np.int32)


def face_areas(V, F):
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def mean_edge_length(V, F):
    edges = np.unique(np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    return float(np.linalg.norm(V[edges[:, 0]] - V[edges[:, 1]], axis=1).mean())


def p1_vertex_gradient(V, F, f):
    """Baseline (the paper's DEC comparison): the per-face P1 gradient, averaged to vertices weighted by face area.
    Returns (n, 3)."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    normal2 = np.cross(b - a, c - a)  # twice the area times the unit normal
    area2 = np.linalg.norm(normal2, axis=1)
    unit = normal2 / area2[:, None]
    # grad = sum_i f_i (n x e_i) / (2A), e_i the edge opposite vertex i, counter-clockwise about n.
    g = (f[F[:, 0], None] * np.cross(unit, c - b) + f[F[:, 1], None] * np.cross(unit, a - c)
         + f[F[:, 2], None] * np.cross(unit, b - a)) / area2[:, None]
    out = np.zeros((len(V), 3))
    weight = np.zeros(len(V))
    for k in range(3):
        np.add.at(out, F[:, k], area2[:, None] * g)
        np.add.at(weight, F[:, k], area2)
    return out / weight[:, None]


def apply_gradient(G, f):
    """(n, 3) gradient from the module's (3n x n) operator (rows x0, y0, z0, x1, ...)."""
    return (G @ f).reshape(-1, 3)


def convergence_order(h, err):
    """Least-squares slope of log(err) against log(h)."""
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


# The paper's Section 5.3 test surfaces (graphs z = s(x, y) over [0,1]^2, from Xu 2004) with f = xy.
SURFACES = {
    "sphere_cap": (lambda x, y: np.sqrt(1 - (x - .5) ** 2 - (y - .5) ** 2),
                   lambda x, y: (-(x - .5) / np.sqrt(1 - (x - .5) ** 2 - (y - .5) ** 2),
                                 -(y - .5) / np.sqrt(1 - (x - .5) ** 2 - (y - .5) ** 2))),
    "tanh": (lambda x, y: np.tanh(9 * y - 9 * x),
             lambda x, y: (-9 / np.cosh(9 * y - 9 * x) ** 2, 9 / np.cosh(9 * y - 9 * x) ** 2)),
}


def lift(V, surface):
    V = V.copy()
    V[:, 2] = SURFACES[surface][0](V[:, 0], V[:, 1])
    return V


def exact_gradient_xy(V, surface):
    """Exact surface gradient of f = xy on the graph z = s(x, y): the tangential projection of the ambient gradient
    (y, x, 0) of the extension f(x, y, z) = xy, with the graph's normal (-s_x, -s_y, 1) / |.|. This equals
    g^{ij} f_j chi_i with E = 1 + s_x^2, F = s_x s_y, G = 1 + s_y^2."""
    x, y = V[:, 0], V[:, 1]
    sx, sy = SURFACES[surface][1](x, y)
    n = np.column_stack([-sx, -sy, np.ones_like(x)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    ambient = np.column_stack([y, x, np.zeros_like(x)])
    return ambient - np.sum(ambient * n, axis=1, keepdims=True) * n


def gradient_study_level(gradient_operator, surface, kind, n):
    """One level of the Section 5.3 study, f = xy on `surface` over an n x n "regular" or "irregular" mesh:
    (mean edge length, |ours - exact| and |P1 - exact| per vertex, mask of interior vertices)."""
    V, F = grid(n) if kind == "regular" else irregular_grid(n, np.random.default_rng(n))
    V = lift(V, surface)
    f = V[:, 0] * V[:, 1]
    exact = exact_gradient_xy(V, surface)
    ours = np.linalg.norm(apply_gradient(gradient_operator(V, F), f) - exact, axis=1)
    baseline = np.linalg.norm(p1_vertex_gradient(V, F, f) - exact, axis=1)
    interior = np.all((V[:, :2] > 0) & (V[:, :2] < 1), axis=1)
    return mean_edge_length(V, F), ours, baseline, interior


def revolution(profile, around):
    """Closed surface of revolution about z from a profile [(r, z), ...] running pole to pole (r = 0 at both ends),
    `around` vertices per ring, quads split along one diagonal, outward winding."""
    profile = np.asarray(profile, float)
    rings = profile[1:-1]
    theta = 2 * np.pi * np.arange(around) / around
    V = [[0.0, 0.0, profile[0, 1]]]
    for r, z in rings:
        V.extend(np.column_stack([r * np.cos(theta), r * np.sin(theta), np.full(around, z)]))
    V.append([0.0, 0.0, profile[-1, 1]])
    V = np.array(V)
    top = len(V) - 1
    F = []

    def ring(k):
        return 1 + k * around + np.arange(around)

    def nxt(a):  # each ring vertex's neighbour around the axis
        return np.roll(a, -1)

    a = ring(0)
    F.extend(np.column_stack([np.zeros(around, int), nxt(a), a]))
    for k in range(len(rings) - 1):
        a, b = ring(k), ring(k + 1)
        F.extend(np.column_stack([a, nxt(a), nxt(b)]))
        F.extend(np.column_stack([a, nxt(b), b]))
    a = ring(len(rings) - 1)
    F.extend(np.column_stack([a, nxt(a), np.full(around, top)]))
    return V, np.array(F, dtype=np.int32)


def arc_length_profile(points, samples):
    """Resamples a polyline profile [(r, z), ...] at `samples` + 1 points equally spaced in arc length."""
    points = np.asarray(points, float)
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    t = np.linspace(0, s[-1], samples + 1)
    return np.column_stack([np.interp(t, s, points[:, 0]), np.interp(t, s, points[:, 1])])


def limb(samples=260, around=96, body=1.0, radius=0.35, length=1.5):
    """A sphere (the body) with a cylinder (the limb, rounded tip) growing out along +z: one concave crease ring
    where they meet, at z = crease. Returns V, F, crease z, and the profile's arc-length spacing."""
    crease = np.sqrt(body ** 2 - radius ** 2)
    V, F, spacing = body_and_limb(crease, crease, np.zeros((0, 2)), samples, around, body, radius, length)
    return V, F, crease, spacing


def filleted_limb(fillet, samples=260, around=96, body=1.0, radius=0.35, length=1.5):
    """The limb with its crease rounded: a circular arc of radius `fillet` in the profile, tangent to the body and
    to the limb, so the concave curvature is 1 / fillet all across it and the crease is a band, not a ring. Returns
    V, F, the z range of the band (low, high) and the profile's arc-length spacing."""
    high = np.sqrt((body + fillet) ** 2 - (radius + fillet) ** 2)  # the arc's centre and its end on the limb
    low = high * body / (body + fillet)                               # its end on the body
    a = np.linspace(np.arctan2(low - high, (radius + fillet) * (body / (body + fillet) - 1)), -np.pi, 200)[1:]
    arc = np.column_stack([radius + fillet + fillet * np.cos(a), high + fillet * np.sin(a)])
    V, F, spacing = body_and_limb(low, high, arc, samples, around, body, radius, length)
    return V, F, (low, high), spacing


def body_and_limb(low, high, joint, samples, around, body, radius, length):
    """The limb's surface of revolution: the body's sphere up to z = low, the profile points `joint` (from the
    sphere to the limb's foot, that excluded), the limb from z = high and its rounded tip. Returns V, F and the
    profile's arc-length spacing."""
    phi = np.linspace(-np.pi / 2, np.arcsin(low / body), 400)
    sphere = np.column_stack([body * np.cos(phi), body * np.sin(phi)])
    shaft = np.column_stack([np.full(200, radius), np.linspace(high, high + length, 200)])
    t = np.linspace(0, np.pi / 2, 100)
    tip = np.column_stack([radius * np.cos(t), high + length + radius * np.sin(t)])
    profile = arc_length_profile(np.vstack([sphere, joint, shaft[1:], tip[1:]]), samples)
    spacing = float(np.linalg.norm(np.diff(profile, axis=0), axis=1).mean())
    V, F = revolution(profile, around)
    return V, F, spacing


def bump_blob(level):
    """An icosphere (20 * 4^level faces) with a round bump on top: a concave crease ring at its foot (z about 0.62)
    and a convex shoulder above it. The same shape at every level, for resolution studies."""
    V, F = icosphere(level)
    r = 1 + 0.35 / (1 + np.exp(-(V[:, 2] - 0.7) / 0.04))
    return V * r[:, None], F


def polyline_distance(points, curve, closed=True):
    """Distance from each point (k, 3) to the polyline through curve (n, 3)."""
    a, b = curve[:-1], curve[1:]
    if closed:
        a, b = np.vstack([a, curve[-1:]]), np.vstack([b, curve[:1]])
    ab = b - a
    t = (np.einsum("pk,sk->ps", points, ab) - np.einsum("sk,sk->s", a, ab)) / np.maximum(
        np.einsum("sk,sk->s", ab, ab), 1e-300)
    closest = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    return np.linalg.norm(points[:, None] - closest, axis=2).min(axis=1)


def fan(n):
    """A unit disc triangulated as a fan of n faces around its centre (a disc's fill in Blender, a cone's cap),
    inside two rings of quads split in two (out to radius 1.1); returns V, F and labels cutting it through the
    centre (off the rim's vertices on the y axis)."""
    V, F = fan_in_annulus(n, rings=2, outer=1.1)
    return V, F, (V[F].mean(axis=1)[:, 0] > 0.013).astype(np.int32)


def fan_in_annulus(n, rings=10, outer=2.0):
    """A unit disc triangulated as a fan of n faces around its centre (spokes one unit long, many mean edges), inside
    an annulus of `rings` rings of quads split in two out to radius `outer`, in the plane z = 0; returns V, F."""
    angle = 2 * np.pi * np.arange(n) / n
    V = np.vstack([np.zeros((1, 3))] + [np.column_stack([r * np.cos(angle), r * np.sin(angle), np.zeros(n)])
                                        for r in np.linspace(1.0, outer, rings + 1)])
    i = np.arange(n)
    at = lambda r, k: 1 + r * n + k % n  # noqa: E731
    F = [np.column_stack([np.zeros(n, int), at(0, i), at(0, i + 1)])]
    for r in range(rings):
        F += [np.column_stack([at(r, i), at(r + 1, i), at(r + 1, i + 1)]),
              np.column_stack([at(r, i), at(r + 1, i + 1), at(r, i + 1)])]
    return V, np.vstack(F).astype(np.int32)


def capped_cylinder(around=32, rings=8):
    """A cylinder of radius 1 from z = -1 to 1 as Blender makes one: `rings` rings of quads split in two, each cap
    filled from one rim vertex (an n-gon triangulated, every cap face on the rim); returns V, F."""
    angle = 2 * np.pi * np.arange(around) / around
    V = np.vstack([np.column_stack([np.cos(angle), np.sin(angle), np.full(around, z)])
                   for z in np.linspace(-1, 1, rings + 1)])
    i = np.arange(around)
    at = lambda r, k: r * around + k % around  # noqa: E731
    F = []
    for r in range(rings):
        F += [np.column_stack([at(r, i), at(r, i + 1), at(r + 1, i + 1)]),
              np.column_stack([at(r, i), at(r + 1, i + 1), at(r + 1, i)])]
    k = np.arange(1, around - 1)
    F += [np.column_stack([at(0, 0 * k), at(0, k + 1), at(0, k)]),
          np.column_stack([at(rings, 0 * k), at(rings, k), at(rings, k + 1)])]
    return V, np.vstack(F).astype(np.int32)


def subdivided(V, F, labels):
    """Each face split in four at its edges' midpoints (the same surface); returns V, F and the labels carried to
    the four children."""
    edges = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    unique, index = np.unique(edges, axis=0, return_inverse=True)
    mid = len(V) + index.reshape(3, len(F)).T  # the midpoints of each face's edges 01, 12, 20
    V = np.vstack([V, 0.5 * (V[unique[:, 0]] + V[unique[:, 1]])])
    a, b, c = F.T
    ab, bc, ca = mid.T
    F = np.vstack([np.column_stack(t) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    return V, F.astype(np.int32), np.tile(labels, 4)


def cube():
    """A cube of side 2 centred at the origin, two triangles per side wound outward; returns V, F and each face's
    side (0-5)."""
    V = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    F = np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))], np.int32)
    return V, F, np.repeat(np.arange(6), 2).astype(np.int32)
