"""Refinement quality on the Princeton Segmentation Benchmark subset in ../shared/data/psb.

    PYTHONPATH=build nice /usr/bin/python3 bench/psb_evaluate.py [--models N] [--max-steps -1] [--jobs 2]
    PYTHONPATH=build /usr/bin/python3 bench/psb_evaluate.py --tables-only      # re-tabulate the cached runs

For every model: refine each automatic segmentation (CGAL SDF k5 l0.26, l0.08, VSA), human segmentation 0
displaced (at every boundary one side grown by 2 rings everywhere and by rings 3-4 in random faces, so it is jagged;
"human0_displaced" grows the smaller label, "human0_displaced_other" the larger one) and human segmentation 0 as it is;
score before and after against all human segmentations of the model (Princeton metrics, mean over references).
Curves are scored too (face labels cannot see sub-face gains): mean distance from curve points to the nearest human
cut, in mean edge lengths h, boundary length and jaggedness (length over the length after 3 passes of smoothing along
the curve, minus 1). The "before" curves are those of the same engine run with max_steps=0, search_width=0 (the label boundary
converted to level sets and back, through edge midpoints), so before and after use the same representation.
Extra runs on every 4th model (10 of 38), input SDF l0.26: keep_segments=True, and the semi-implicit scheme at
time_step = 0.25 h^2 and at its automatic step.
Per-model results are cached in --cache; writes docs/evaluation_tables.md, docs/psb_evaluation.json and
docs/img/psb_evaluation.png.
"""
import argparse
import ast
import concurrent.futures
import json
import pathlib
import time

import numpy as np
from scipy.spatial import cKDTree

ROOT = pathlib.Path(__file__).resolve().parent.parent
CATEGORIES = ["Human", "Cup", "Glasses", "Airplane", "Ant", "Chair", "Octopus", "Table", "Teddy", "Hand", "Plier",
              "Fish", "Bird", "Armadillo", "Bust", "Mech", "Bearing", "Vase", "FourLeg"]
AUTOMATIC = ["CGAL_SDF_k5_l0.26", "CGAL_SDF_k5_l0.08", "CGAL_VSA_ByModel"]
DEFAULT_PSB = ROOT.parent / "shared" / "data" / "psb"


def model_ids(psb):
    return [int(x) for x in (psb / "ids.txt").read_text().split()]


def human_segmentations(psb, model):
    """The model's human segmentations, in the benchmark's order (segmentation 0 first)."""
    files = sorted((psb / "seg" / "Benchmark" / str(model)).glob("*.seg"), key=lambda p: int(p.stem.split("_")[1]))
    return [np.loadtxt(p, dtype=np.int32) for p in files]


def category(model):
    """PSB ids run 1-400 in blocks of 20 per category, with no models 261-280 (the README's (id - 1) // 20 holds
    only up to 260)."""
    block = (model - 1) // 20
    return CATEGORIES[block - 1 if block > 13 else block]


INPUTS = AUTOMATIC + ["human0_displaced", "human0_displaced_other", "human0"]
METRICS = ["CD", "RI", "HD", "GCEf", "LCEf"]


def edges_and_faces(F):
    """Each interior edge (vertex pair) with its two faces (closed manifold meshes: every edge has two faces)."""
    edges = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    faces = np.tile(np.arange(len(F)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    e, f = edges[order], faces[order]
    same = np.all(e[1:] == e[:-1], axis=1)
    return e[:-1][same], np.column_stack([f[:-1][same], f[1:][same]])


def displace(pairs, labels, rng, other_side=False):
    """At every boundary the segment with the smaller label (the larger one with other_side) grows into its
    neighbour: 2 rings everywhere, rings 3 and 4 only into a random half of the faces, so the boundary is displaced
    by 2-4 rings and jagged."""
    out = labels.copy()
    patch = rng.random(len(labels)) < 0.5
    for ring in range(4):
        a, b = out[pairs[:, 0]], out[pairs[:, 1]]
        sign = -1 if other_side else 1
        first = sign * a < sign * b
        second = sign * b < sign * a
        grow_into = np.concatenate([pairs[:, 1][first], pairs[:, 0][second]])
        winner = np.concatenate([a[first], b[second]])
        keep = np.ones(len(grow_into), bool) if ring < 2 else patch[grow_into]
        out[grow_into[keep]] = winner[keep]
    return out


def cut_tree(V, edges, pairs, labels, samples=8):
    """KD-tree over points sampled densely along the cut edges of a labelling (error <= h / (2 samples))."""
    cut = edges[labels[pairs[:, 0]] != labels[pairs[:, 1]]]
    if len(cut) == 0:
        return None
    t = np.linspace(0, 1, samples + 1)[None, :, None]
    pts = V[cut[:, 0]][:, None] * (1 - t) + V[cut[:, 1]][:, None] * t
    return cKDTree(pts.reshape(-1, 3))


def curve_measures(curves, trees, h):
    """Distance of the curve points (vertices and segment midpoints) to the nearest human cut (mean over humans),
    length and jaggedness, in mean edge lengths h."""
    points, length, smooth_length = [], 0.0, 0.0
    for c in curves:
        p = np.asarray(c["points"])
        q = np.roll(p, -1, 0)[:len(p)] if c["closed"] else p[1:]
        p0 = p[:len(q)]
        points += [p0, 0.5 * (p0 + q)]
        length += np.linalg.norm(q - p0, axis=1).sum()
        s = p.copy()
        for _ in range(3):
            if c["closed"]:
                s = (np.roll(s, 1, 0) + s + np.roll(s, -1, 0)) / 3
            elif len(s) > 2:
                s[1:-1] = (s[:-2] + s[1:-1] + s[2:]) / 3
        sq = np.roll(s, -1, 0) if c["closed"] else s[1:]
        smooth_length += np.linalg.norm(sq - s[:len(sq)], axis=1).sum()
    if not points or length == 0:
        return {"dist": np.nan, "length": 0.0, "jagged": np.nan}
    points = np.vstack(points)
    dist = [tree.query(points)[0].mean() / h for tree in trees if tree is not None]
    return {"dist": float(np.mean(dist)) if dist else np.nan, "length": float(length / h),
            "jagged": float(length / max(smooth_length, 1e-300) - 1)}


def scores(native, V, F, labels, truths):
    rows = [native.evaluate_segmentation(V, F, labels, t) for t in truths]
    out = {}
    for m in METRICS:
        values = [r[m] for r in rows if m != "CD" or r.get("CD_defined", True)]
        out[m] = float(np.mean(values)) if values else np.nan
    return out


def evaluate_model(native, psb, model, max_steps, scheme_model, engine_options):
    V, F = native.read_mesh(str(psb / "off" / f"{model}.off"))
    edges, pairs = edges_and_faces(F)
    h = float(np.linalg.norm(V[edges[:, 0]] - V[edges[:, 1]], axis=1).mean())
    truths = human_segmentations(psb, model)
    trees = [cut_tree(V, edges, pairs, t) for t in truths]
    labels = {name: np.loadtxt(psb / "seg" / name / f"{model}.seg", dtype=np.int32) for name in AUTOMATIC}
    labels["human0_displaced"] = displace(pairs, truths[0], np.random.default_rng(model))
    labels["human0_displaced_other"] = displace(pairs, truths[0], np.random.default_rng(model), other_side=True)
    labels["human0"] = truths[0]
    runs = [(name, "explicit", {}) for name in INPUTS]
    if scheme_model:
        runs.append(("CGAL_SDF_k5_l0.26", "explicit keep_segments", {"keep_segments": True}))
        runs.append(("CGAL_SDF_k5_l0.26", "semi_implicit dt=0.25h^2",
                     {"scheme": "semi_implicit", "time_step": 0.25 * h * h}))
        runs.append(("CGAL_SDF_k5_l0.26", "semi_implicit auto dt", {"scheme": "semi_implicit"}))
    base = {}
    records = []
    for name, run, options in runs:
        if name not in base:  # conversion only: the "before" curves, and what the conversion alone does to scores
            # search_width=0: the input's own boundary (max_steps=0 alone would still run the boundary search)
            out0 = native.refine(V, F, labels[name], max_steps=0, search_width=0)
            base[name] = (curve_measures(out0["curves"], trees, h),
                          scores(native, V, F, out0["face_labels"], truths)["CD"], len(np.unique(out0["face_labels"])))
        try:
            out = native.refine(V, F, labels[name], max_steps=max_steps, **{**engine_options, **options})
        except RuntimeError as error:
            print(f"{model:4d} {name:18s} {run:26s} FAILED: {error}", flush=True)
            records.append({"model": model, "input": name, "run": run,
                            "faces": len(F), "error": str(error)})
            continue
        report = out["report"]
        seconds = report["seconds"]["total"]  # the engine's CPU seconds: two models run at once here
        kinds = [e["kind"] for e in report["events"]]
        before_curves, cd_converted, segments_converted = base[name]
        after_curves = curve_measures(out["curves"], trees, h)
        rec = {
            "model": model, "input": name, "run": run,
            "vertices": len(V), "faces": len(F), "seconds": seconds, "reinit_seconds": report["seconds"].get("reinitialise", np.nan),
            "reinitialisations": report.get("reinitialisations"), "steps": report["steps"],
            "converged": bool(report["converged"]), "reason": report.get("reason", ""),
            "time_step_h2": report.get("time_step", np.nan) / h ** 2,
            "energy_before": report["energy_before"], "energy_after": report["energy_after"],
            "segments_before": int(len(np.unique(labels[name]))),
            "segments_after": int(len(np.unique(out["face_labels"]))),
            "vertex_segments_after": int(len(np.unique(out["vertex_labels"]))),
            "segments_converted": int(segments_converted), "vanished": kinds.count("vanished"), "events": {k: kinds.count(k) for k in set(kinds)},
            "before": scores(native, V, F, labels[name], truths), "CD_converted": cd_converted,
            "after": scores(native, V, F, out["face_labels"], truths),
            "curve_before": before_curves, "curve_after": after_curves,
        }
        records.append(rec)
        print(f"{model:4d} {name:18s} {run:26s} {len(F):6d} f {seconds:6.1f} s {rec['steps']:4d} st "
              f"{'conv' if rec['converged'] else 'cap '} CD {rec['before']['CD']:.3f} -> {rec['after']['CD']:.3f} "
              f"dist {before_curves['dist']:.2f} -> {after_curves['dist']:.2f} h  jag {before_curves['jagged']:.3f}"
              f" -> {after_curves['jagged']:.3f}  seg {rec['segments_before']} -> {rec['segments_after']}",
              flush=True)
    return records


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--psb", default=str(DEFAULT_PSB))
    parser.add_argument("--out", default=str(ROOT / "docs"))
    parser.add_argument("--cache", default="/tmp/psb_evaluate")
    parser.add_argument("--models", type=int, default=0, help="only the first N models (0 = all)")
    parser.add_argument("--max-steps", type=int, default=-1, help="-1 = the engine's automatic cap")
    parser.add_argument("--jobs", type=int, default=2, help="models refined concurrently (the GIL is released)")
    parser.add_argument("--tables-only", action="store_true", help="only tabulate the cached results")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="an engine option for every run, e.g. --set explicit_stability=0.9 (a Python literal)")
    parser.add_argument("--rerun", action="store_true", help="refine again the models already in the cache")
    args = parser.parse_args()
    psb = pathlib.Path(args.psb)
    cache = pathlib.Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    ids = model_ids(psb)
    if args.models:
        ids = ids[:args.models]
    engine_options = {key: ast.literal_eval(value) for key, value in (item.split("=", 1) for item in args.set)}
    if not args.tables_only:
        import _segrefine as native

        def one(i_model):
            i, model = i_model
            if (cache / f"{model}.json").exists() and not args.rerun:
                return
            records = evaluate_model(native, psb, model, args.max_steps, i % 4 == 0, engine_options)
            (cache / f"{model}.json").write_text(json.dumps(records))
        start = time.perf_counter()
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            list(pool.map(one, enumerate(ids)))
        print(f"total {time.perf_counter() - start:.0f} s wall", flush=True)
    records = [r for m in ids if (cache / f"{m}.json").exists() for r in json.loads((cache / f"{m}.json").read_text())]
    failed = [r for r in records if "error" in r]
    records = [r for r in records if "error" not in r]
    out_dir = pathlib.Path(args.out)
    (out_dir / "img").mkdir(parents=True, exist_ok=True)
    (out_dir / "psb_evaluation.json").write_text(
        "[\n" + ",\n".join(json.dumps(round_floats(r)) for r in records) + "\n]\n")
    write_tables(records, failed, out_dir, len({r["model"] for r in records}))
    plot(records, out_dir / "img" / "psb_evaluation.png")


def round_floats(x):
    if isinstance(x, float):
        return round(x, 4)
    if isinstance(x, dict):
        return {k: round_floats(v) for k, v in x.items()}
    return x


def mean(rows, get):
    vals = [get(r) for r in rows]
    vals = [v for v in vals if v is not None and v == v]
    return float(np.mean(vals)) if vals else np.nan


def has_cd(r):
    """CD is defined before, after the conversion and after refinement (each labelling has a cut)."""
    return all(v == v for v in (r["before"]["CD"], r["CD_converted"], r["after"]["CD"]))


def summarise(rows):
    paired = [r for r in rows if has_cd(r)]  # CD's change is measured on the same models before and after
    better = sum(r["after"]["CD"] < r["before"]["CD"] for r in paired)
    worse = sum(r["after"]["CD"] > r["before"]["CD"] for r in paired)
    cells = [f"{mean(paired, lambda r: r['before']['CD']):.3f}", f"{mean(paired, lambda r: r['CD_converted']):.3f}",
             f"{mean(paired, lambda r: r['after']['CD']):.3f}", f"{better}/{worse}/{len(paired)}"]
    for m in ["RI", "HD"]:
        cells += [f"{mean(rows, lambda r: r['before'][m]):.3f}", f"{mean(rows, lambda r: r['after'][m]):.3f}"]
    for k, fmt in [("dist", "{:.2f}"), ("length", "{:.0f}"), ("jagged", "{:.3f}")]:
        cells += [fmt.format(mean(rows, lambda r: r["curve_before"][k])),
                  fmt.format(mean(rows, lambda r: r["curve_after"][k]))]
    cells += [str(sum(r["segments_before"] for r in rows)), str(sum(r["segments_converted"] for r in rows)),
              str(sum(r["segments_after"] for r in rows)), str(sum(r["vertex_segments_after"] for r in rows)),
              f"{sum(not r['converged'] for r in rows)}/{len(rows)}", f"{mean(rows, lambda r: r['seconds']):.1f}"]
    return " | ".join(cells)


HEADER = ("| | CD in | CD conv. only | CD out | CD better/worse/n | RI in | RI out | HD in | HD out | dist before (h) "
          "| dist after (h) | length before (h) | length after (h) | jagged before | jagged after | segments in "
          "| segments conv. only | segments out | vertex segments out | step cap | s/run |\n|" + "---|" * 21 + "\n")


def write_tables(records, failed, out_dir, n_models):
    lines = ["# PSB evaluation tables\n\n",
             f"Generated by `bench/psb_evaluate.py` ({n_models} models; see evaluation.md for the command and the "
             "discussion). Scores are means over models of the mean over all human segmentations of the model; lower "
             "is better. CD columns are means over the models whose labels have a cut before, after the conversion and after "
             "refinement (n in better/worse/n; a model whose refinement leaves one segment has no CD). CD in: the input labels; CD conv. only: the labels after max_steps=0, search_width=0 (level sets built "
             "and converted back, no flow); CD out: after refinement. better/worse/n: models whose CD decreased / "
             "increased. dist: mean distance of curve points to the nearest human cut; length: total boundary "
             "length; both in mean edge lengths h. Before-curves are those curves. segments: summed over "
             "models (faces; vertex segments counts the labels left on vertices, where keep_segments acts). step cap: runs that stopped at the step cap instead of converging.\n"]
    kinds = sorted({(r["input"], r["run"]) for r in records}, key=lambda k: (INPUTS.index(k[0]), k[1]))
    lines.append("\n## Overall\n\n" + HEADER.replace("| |", "| input, run |", 1))
    for name, run in kinds:
        rows = [r for r in records if (r["input"], r["run"]) == (name, run)]
        lines.append(f"| {name}, {run} ({len(rows)} models) | {summarise(rows)} |\n")
    for name, run in kinds:
        rows = [r for r in records if (r["input"], r["run"]) == (name, run)]
        if len({category(r["model"]) for r in rows}) < 2:
            continue
        lines.append(f"\n## {name}, {run}: per category\n\n" + HEADER)
        for cat in CATEGORIES:
            sub = [r for r in rows if category(r["model"]) == cat]
            if sub:
                lines.append(f"| {cat} | {summarise(sub)} |\n")
        lines.append(f"| **all** | {summarise(rows)} |\n")
    scheme_models = {r["model"] for r in records if r["run"].startswith("semi")}
    if scheme_models:
        lines.append(f"\n## Schemes on the same {len(scheme_models)} models (input CGAL_SDF_k5_l0.26)\n\n"
                     "| run | dt (h^2) | CD in | CD out | CD better/worse | steps | step cap | s/run | reinit s/run "
                     "| segments out |\n|---|---|---|---|---|---|---|---|---|---|\n")
        for run in ["explicit", "explicit keep_segments", "semi_implicit dt=0.25h^2", "semi_implicit auto dt"]:
            rows = [r for r in records if r["model"] in scheme_models and r["run"] == run
                    and r["input"] == "CGAL_SDF_k5_l0.26"]
            paired = [r for r in rows if has_cd(r)]
            if rows:
                lines.append(
                    f"| {run} | {mean(rows, lambda r: r['time_step_h2']):.3f} | "
                    f"{mean(paired, lambda r: r['before']['CD']):.3f} | {mean(paired, lambda r: r['after']['CD']):.3f} | "
                    f"{sum(r['after']['CD'] < r['before']['CD'] for r in rows)}/"
                    f"{sum(r['after']['CD'] > r['before']['CD'] for r in rows)} | "
                    f"{mean(rows, lambda r: r['steps']):.0f} | {sum(not r['converged'] for r in rows)}/{len(rows)} | "
                    f"{mean(rows, lambda r: r['seconds']):.1f} | {mean(rows, lambda r: r['reinit_seconds']):.1f} | "
                    f"{sum(r['segments_after'] for r in rows)} |\n")
    lines.append(time_by_size(records))
    for r in failed:
        lines.append(f"\nFailed: model {r['model']}, {r['input']}, {r['run']}: {r['error']}\n")
    (out_dir / "evaluation_tables.md").write_text("".join(lines))


def time_by_size(records):
    """Engine CPU seconds (precompute included) of the default runs, by mesh size: the 0.5 s target for 10K-30K vertices."""
    rows = [r for r in records if r["run"] == "explicit" and "vertices" in r]
    lines = ["\n## Engine time by mesh size (default explicit runs, every input; CPU s, precompute included)\n\n"
             "| vertices | runs | median s | max s | under 0.5 s | converged |\n|---|---|---|---|---|---|\n"]
    for low, high in [(0, 10_000), (10_000, 30_000), (30_000, 10**9)]:
        sub = [r for r in rows if low <= r["vertices"] < high]
        if sub:
            t = np.array([r["seconds"] for r in sub])
            lines.append(f"| {low // 1000}K-{'' if high > 10**8 else f'{high // 1000}K'} | {len(sub)} | "
                         f"{np.median(t):.2f} | {t.max():.2f} | {int((t < 0.5).sum())} | "
                         f"{sum(r['converged'] for r in sub)} |\n")
    return "".join(lines)


def plot(records, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4, figsize=(20, 4.8))
    main_runs = [r for r in records if r["run"] == "explicit"]
    steps = max((r["steps"] for r in main_runs), default=0)
    for name in INPUTS:
        rows = [r for r in main_runs if r["input"] == name]
        if rows:
            axes[0].scatter([r["before"]["CD"] for r in rows], [r["after"]["CD"] - r["before"]["CD"] for r in rows],
                            s=14, label=name)
            axes[1].scatter([r["curve_before"]["dist"] for r in rows],
                            [r["curve_after"]["dist"] - r["curve_before"]["dist"] for r in rows], s=14, label=name)
            axes[2].scatter([r["faces"] for r in rows], [r["seconds"] for r in rows], s=14, label=name)
    scheme_models = sorted({r["model"] for r in records if r["run"].startswith("semi")})
    for k, run in enumerate(["explicit", "explicit keep_segments", "semi_implicit auto dt",
                             "semi_implicit dt=0.25h^2"]):
        rows = [r for r in records if r["run"] == run and r["input"] == "CGAL_SDF_k5_l0.26"
                and r["model"] in scheme_models and r["before"]["CD"] == r["before"]["CD"]]
        axes[3].scatter([scheme_models.index(r["model"]) + 0.1 * (k - 1.5) for r in rows],
                        [r["after"]["CD"] - r["before"]["CD"] for r in rows], s=16, label=run)
    axes[3].set_xticks(range(len(scheme_models)), [str(m) for m in scheme_models])
    axes[0].set(xlabel="CD before", ylabel="CD after - CD before", title=f"Cut Discrepancy change (explicit, "
                f"{steps} steps; < 0 = better)")
    axes[1].set(xlabel="distance before (h)", ylabel="after - before (h)",
                title="curve distance to nearest human cut: change")
    axes[2].set(xlabel="faces", ylabel="CPU seconds per refinement", yscale="log",
                title=f"refinement time, explicit, {steps} steps")
    axes[3].set(xlabel="model id (undefined CD: one segment)", ylabel="CD after - CD before",
                title="schemes, input SDF l0.26")
    for ax in axes:
        if ax is not axes[2]:
            ax.axhline(0, color="k", lw=0.8)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


if __name__ == "__main__":
    main()
