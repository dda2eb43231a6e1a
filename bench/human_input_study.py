"""Where the unchanged human input's RI and HD rise comes from: each stage of the refinement alone, on the PSB subset.

    PYTHONPATH=build /usr/bin/python3 bench/human_input_study.py [--inputs human0,human0_displaced_other]

Stages, each a refine() of the same input: the conversion alone (labels -> level sets -> labels,
max_steps=0 search_width=0), the search alone (max_steps=0), the flow alone (search_width=0), the default; and the
default with every face whose label the refinement leaves as the conversion gave it put back to its input label
("unmoved faces kept": a post-process here, to measure what the conversion's relabelling costs). Prints the mean CD,
RI and HD over the 38 models, CD's worst model, the models whose RI rises most, and RI and HD against the other
humans alone (segmentation 0 left out: against itself the input scores 0, so any change costs there)."""
import argparse
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import psb_evaluate  # noqa: E402

STAGES = [("conversion", {"max_steps": 0, "search_width": 0}), ("search", {"max_steps": 0}),
          ("flow", {"search_width": 0}), ("default", {})]


def inputs_of(model_labels, pairs, model):
    human0 = model_labels[0]
    return {"human0": human0,
            "human0_displaced": psb_evaluate.displace(pairs, human0, np.random.default_rng(model)),
            "human0_displaced_other": psb_evaluate.displace(pairs, human0, np.random.default_rng(model),
                                                            other_side=True)}


def study(native, psb, names):
    """{input: {stage: [(model, scores in, scores out, scores in against the others, scores out against them)]}}."""
    table = {name: {stage: [] for stage, _ in STAGES + [("unmoved faces kept", None)]} for name in names}
    for model in psb_evaluate.model_ids(psb):
        V, F = native.read_mesh(str(psb / "off" / f"{model}.off"))
        _, pairs = psb_evaluate.edges_and_faces(F)
        truths = psb_evaluate.human_segmentations(psb, model)
        for name in names:
            labels = inputs_of(truths, pairs, model)[name]
            before = psb_evaluate.scores(native, V, F, labels, truths)
            before_others = psb_evaluate.scores(native, V, F, labels, truths[1:])
            out = {stage: native.refine(V, F, labels, **options)["face_labels"] for stage, options in STAGES}
            out["unmoved faces kept"] = np.where(out["conversion"] == out["default"], labels, out["default"])
            for stage, result in out.items():
                table[name][stage].append((model, before, psb_evaluate.scores(native, V, F, result, truths),
                                           before_others, psb_evaluate.scores(native, V, F, result, truths[1:])))
    return table


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--psb", default=str(psb_evaluate.DEFAULT_PSB))
    parser.add_argument("--inputs", default="human0,human0_displaced,human0_displaced_other")
    args = parser.parse_args()
    import _segrefine as native
    table = study(native, pathlib.Path(args.psb), args.inputs.split(","))
    for name, stages in table.items():
        first = stages["default"]
        print(f"{name}: in CD {np.nanmean([r[1]['CD'] for r in first]):.4f} "
              f"RI {np.mean([r[1]['RI'] for r in first]):.4f} HD {np.mean([r[1]['HD'] for r in first]):.4f}  "
              f"against the others: RI {np.mean([r[3]['RI'] for r in first]):.4f} "
              f"HD {np.mean([r[3]['HD'] for r in first]):.4f}")
        for stage, rows in stages.items():
            cd_change = np.array([a["CD"] - b["CD"] for _, b, a, _, _ in rows])
            ri_change = [(a["RI"] - b["RI"], m) for m, b, a, _, _ in rows]
            rises = ", ".join(f"{m} {d:+.3f}" for d, m in sorted(ri_change, reverse=True)[:3])
            print(f"  {stage:20s} CD {np.nanmean([r[2]['CD'] for r in rows]):.4f} "
                  f"(worst {np.nanmax(cd_change):+.3f})  RI {np.mean([r[2]['RI'] for r in rows]):.4f}  "
                  f"HD {np.mean([r[2]['HD'] for r in rows]):.4f}  against the others: RI "
                  f"{np.mean([r[4]['RI'] for r in rows]):.4f} HD {np.mean([r[4]['HD'] for r in rows]):.4f}  "
                  f"RI rises most: {rises}")


if __name__ == "__main__":
    main()
