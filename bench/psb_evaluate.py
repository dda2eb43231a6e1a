"""Refinement quality on the Princeton Segmentation Benchmark subset in ../shared/data/psb.

    PYTHONPATH=build /usr/bin/python3 bench/psb_evaluate.py [--psb ../shared/data/psb] [--out docs] [--models N]

For every model: refine each automatic segmentation (CGAL SDF k5 l0.26, l0.08, VSA) and human segmentation 0
displaced (one side grown by 2 to 4 rings, varying along the boundary, so it is jagged); score before and after
against all human segmentations of the model (Princeton metrics, mean over references), plus the curves themselves:
the mean distance from the boundary to the nearest human cut, in mean edge lengths (face labels cannot see sub-face
gains), boundary length and jaggedness (boundary length over the length of its 1-ring-smoothed version, minus 1).
Writes docs/evaluation.md tables (per category and overall) and docs/img/psb_evaluation.png.
"""
import argparse
import collections
import json
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
CATEGORIES = ["Human", "Cup", "Glasses", "Airplane", "Ant", "Chair", "Octopus", "Table", "Teddy", "Hand", "Plier",
              "Fish", "Bird", "Armadillo", "Bust", "Mech", "Bearing", "Vase", "FourLeg"]
AUTOMATIC = ["CGAL_SDF_k5_l0.26", "CGAL_SDF_k5_l0.08", "CGAL_VSA_ByModel"]
METRICS = ["CD", "RI", "HD", "GCEf", "LCEf"]


def face_adjacency(F):
    """Pairs of faces sharing an edge (closed manifold meshes: every edge has two faces)."""
    edges = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    faces = np.tile(np.arange(len(F)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    e, f = edges[order], faces[order]
    same = np.all(e[1:] == e[:-1], axis=1)
    return np.column_stack([f[:-1][same], f[1:][same]])


def displace(F, labels, rng):
    """Grows, at every boundary, the segment with the smaller label into its neighbour by 2 rings everywhere and
    rings 3 and 4 only in random patches: a boundary displaced by 2-4 rings and jagged."""
    pairs = face_adjacency(F)
    out = labels.copy()
    patch = rng.random(len(F)) < 0.5
    for ring in range(4):
        a, b = out[pairs[:, 0]], out[pairs[:, 1]]
        grow_into = np.concatenate([pairs[:, 1][a < b], pairs[:, 0][b < a]])
        winner = np.concatenate([a[a < b], b[b < a]])
        keep = np.ones(len(grow_into), bool) if ring < 2 else patch[grow_into]
        out[grow_into[keep]] = winner[keep]
    return out


def cut_edges(F, labels):
    pairs = face_adjacency(F)
    cut = labels[pairs[:, 0]] != labels[pairs[:, 1]]
    shared = []
    for f, g in pairs[cut]:
        common = np.intersect1d(F[f], F[g])
        shared.append(common)
    return np.array(shared, dtype=np.int64).reshape(-1, 2)


def points_to_segments(points, A, B):
    """Distance from each point to the nearest of the segments A[i]-B[i] (chunked brute force)."""
    best = np.full(len(points), np.inf)
    d = B - A
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    for start in range(0, len(points), 256):
        p = points[start:start + 256, None, :]
        t = np.clip(((p - A[None]) * d[None]).sum(axis=2) / dd[None], 0, 1)
        q = A[None] + t[..., None] * d[None]
        best[start:start + 256] = np.sqrt(((p - q) ** 2).sum(axis=2)).min(axis=1)
    return best


def polylines_from_labels(V, F, labels):
    """The label boundary as edge segments (for curve scores of unrefined segmentations)."""
    e = cut_edges(F, labels)
    return V[e[:, 0]], V[e[:, 1]]


def curve_segments(curves):
    A, B = [], []
    for c in curves:
        p = c["points"]
        q = np.roll(p, -1, axis=0) if c["closed"] else p[1:]
        A.append(p[:len(q)])
        B.append(q)
    if not A:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.vstack(A), np.vstack(B)


def jaggedness(A, B, V, F, labels=None, curves=None):
    """Boundary length over the length after smoothing its points (each point averaged with its two
    neighbours along the curve, 3 passes), minus 1: 0 for a straight or round boundary."""
    length = np.linalg.norm(B - A, axis=1).sum()
    if curves is not None:
        smooth_length = 0.0
        for c in curves:
            p = c["points"].copy()
            for _ in range(3):
                if c["closed"]:
                    p = (np.roll(p, 1, 0) + p + np.roll(p, -1, 0)) / 3
                elif len(p) > 2:
                    p[1:-1] = (p[:-2] + p[1:-1] + p[2:]) / 3
            q = np.roll(p, -1, 0) if c["closed"] else p[1:]
            smooth_length += np.linalg.norm(q - p[:len(q)], axis=1).sum()
        return length / max(smooth_length, 1e-300) - 1
    return np.nan


def edge_boundary_as_curves(V, F, labels):
    """Chains the label-boundary edges into polylines so they get the same jaggedness measure as refined curves."""
    e = cut_edges(F, labels)
    neighbours = collections.defaultdict(list)
    for a, b in e:
        neighbours[a].append(b)
        neighbours[b].append(a)
    used = set()
    curves = []
    for a, b in e:
        key = (min(a, b), max(a, b))
        if key in used:
            continue
        chain = [a, b]
        used.add(key)
        while True:
            tail = chain[-1]
            nxt = [w for w in neighbours[tail] if (min(tail, w), max(tail, w)) not in used]
            if len(neighbours[tail]) != 2 or not nxt:
                break
            used.add((min(tail, nxt[0]), max(tail, nxt[0])))
            chain.append(nxt[0])
        closed = chain[-1] == chain[0]
        if closed:
            chain = chain[:-1]
        curves.append({"points": V[np.array(chain)], "closed": closed})
    return curves


def scores(native, V, F, labels, truths):
    rows = [native.evaluate_segmentation(V, F, labels, t) for t in truths]
    out = {}
    for m in METRICS:
        values = [r[m] for r in rows if not (m == "CD" and not r.get("CD_defined", True))]
        out[m] = float(np.mean(values)) if values else np.nan
    return out


def curve_scores(V, F, truths, h, A, B):
    """Mean distance (in mean edge lengths) from boundary points to the nearest human cut, mean over humans."""
    if len(A) == 0:
        return np.nan
    points = np.vstack([A, 0.5 * (A + B)])
    values = []
    for t in truths:
        e = cut_edges(F, t)
        if len(e):
            values.append(points_to_segments(points, V[e[:, 0]], V[e[:, 1]]).mean() / h)
    return float(np.mean(values)) if values else np.nan


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--psb", default=str(ROOT.parent / "shared" / "data" / "psb"))
    parser.add_argument("--out", default=str(ROOT / "docs"))
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--models", type=int, default=0, help="only the first N models (0 = all)")
    parser.add_argument("--max-steps", type=int, default=1000)
    args = parser.parse_args()
    sys.path.insert(0, args.build)
    import _segrefine as native

    psb = pathlib.Path(args.psb)
    ids = [int(x) for x in (psb / "ids.txt").read_text().split()]
    if args.models:
        ids = ids[:args.models]
    rng = np.random.default_rng(7)
    records = []
    for model in ids:
        V, F = native.read_mesh(str(psb / "off" / f"{model}.off"))
        h = float(np.mean(np.linalg.norm(V[F[:, [1, 2, 0]]] - V[F], axis=2)))
        human_files = sorted((psb / "seg" / "Benchmark" / str(model)).glob("*.seg"),
                             key=lambda p: int(p.stem.split("_")[1]))
        truths = [np.loadtxt(p, dtype=np.int32) for p in human_files]
        cases = [(name, np.loadtxt(psb / "seg" / name / f"{model}.seg", dtype=np.int32)) for name in AUTOMATIC]
        cases.append(("human0_displaced", displace(F, truths[0], rng)))
        for name, labels in cases:
            start = time.perf_counter()
            out = native.refine(V, F, labels, max_steps=args.max_steps)
            seconds = time.perf_counter() - start
            before_curves = edge_boundary_as_curves(V, F, labels)
            A0, B0 = curve_segments(before_curves)
            A1, B1 = curve_segments(out["curves"])
            rec = {
                "model": model, "category": CATEGORIES[(model - 1) // 20], "input": name, "faces": len(F),
                "seconds": seconds, "steps": out["report"]["steps"], "converged": out["report"]["converged"],
                "segments_before": len(np.unique(labels)), "segments_after": len(np.unique(out["face_labels"])),
                "before": scores(native, V, F, labels, truths),
                "after": scores(native, V, F, out["face_labels"], truths),
                "curve_distance_before": curve_scores(V, F, truths, h, A0, B0),
                "curve_distance_after": curve_scores(V, F, truths, h, A1, B1),
                "length_before": float(np.linalg.norm(B0 - A0, axis=1).sum() / h),
                "length_after": float(np.linalg.norm(B1 - A1, axis=1).sum() / h),
                "jagged_before": jaggedness(A0, B0, V, F, curves=before_curves),
                "jagged_after": jaggedness(A1, B1, V, F, curves=out["curves"]),
            }
            records.append(rec)
            print(f"{model:4d} {name:20s} {len(F):6d} faces {seconds:6.2f} s  CD {rec['before']['CD']:.3f} -> "
                  f"{rec['after']['CD']:.3f}  curve dist {rec['curve_distance_before']:.2f} -> "
                  f"{rec['curve_distance_after']:.2f} h  jagged {rec['jagged_before']:.3f} -> "
                  f"{rec['jagged_after']:.3f}  segments {rec['segments_before']} -> {rec['segments_after']}",
                  flush=True)
    out_dir = pathlib.Path(args.out)
    (out_dir / "img").mkdir(parents=True, exist_ok=True)
    (out_dir / "psb_evaluation.json").write_text(json.dumps(records, indent=1))
    write_tables(records, out_dir, " ".join(sys.argv))
    plot(records, out_dir / "img" / "psb_evaluation.png")


def summarise(rows):
    def mean(key, sub=None):
        vals = [r[key][sub] if sub else r[key] for r in rows]
        vals = [v for v in vals if v == v]
        return np.mean(vals) if vals else np.nan
    better = sum(1 for r in rows if r["after"]["CD"] < r["before"]["CD"])
    return (f"{mean('before', 'CD'):.3f} | {mean('after', 'CD'):.3f} | {better}/{len(rows)} | "
            f"{mean('before', 'RI'):.3f} | {mean('after', 'RI'):.3f} | {mean('before', 'HD'):.3f} | "
            f"{mean('after', 'HD'):.3f} | {mean('curve_distance_before'):.2f} | {mean('curve_distance_after'):.2f} | "
            f"{mean('length_before'):.0f} | {mean('length_after'):.0f} | {mean('jagged_before'):.3f} | "
            f"{mean('jagged_after'):.3f} | {mean('seconds'):.2f}")


HEADER = ("| | CD before | CD after | CD better | RI before | RI after | HD before | HD after | curve dist before (h) "
          "| curve dist after (h) | length before (h) | length after (h) | jagged before | jagged after | s |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")


def write_tables(records, out_dir, command):
    lines = ["# Evaluation on the Princeton Segmentation Benchmark subset\n",
             f"Produced by `{command}` (38 models, 2 per category; scores are means over all human segmentations of "
             "a model, lower is better; h = mean edge length).\n"]
    for name in sorted({r["input"] for r in records}):
        rows = [r for r in records if r["input"] == name]
        lines.append(f"\n## Input: {name}\n\n" + HEADER)
        for cat in CATEGORIES:
            sub = [r for r in rows if r["category"] == cat]
            if sub:
                lines.append(f"| {cat} | {summarise(sub)} |\n")
        lines.append(f"| **all** | {summarise(rows)} |\n")
    (out_dir / "evaluation_tables.md").write_text("".join(lines))


def plot(records, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    inputs = sorted({r["input"] for r in records})
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for name in inputs:
        rows = [r for r in records if r["input"] == name]
        axes[0].scatter([r["before"]["CD"] for r in rows], [r["after"]["CD"] for r in rows], s=12, label=name)
        axes[1].scatter([r["curve_distance_before"] for r in rows], [r["curve_distance_after"] for r in rows], s=12,
                        label=name)
    for ax, title in zip(axes, ["Cut Discrepancy", "curve distance to nearest human cut (edge lengths)"]):
        lim = max(ax.get_xlim()[1], ax.get_ylim()[1])
        ax.plot([0, lim], [0, lim], "k--", lw=0.8)
        ax.set_xlabel("before refinement")
        ax.set_ylabel("after refinement")
        ax.set_title(title + " (below the diagonal = better)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
