"""Mean CD against the human segmentations as a function of the step budget, for every input kind of
bench/psb_evaluate.py, with the default refinement energy and with the paper's pure flow (search_width 0,
fidelity 0), on every 8th model of the PSB subset (5 models). Budget 0 is the conversion alone (for the default:
the boundary search alone); "auto" is the automatic cap, where runs end stationary. Writes the plot
docs/img/cd_vs_steps.png and prints the table.

    PYTHONPATH=build nice /usr/bin/python3 bench/cd_vs_steps.py [--psb ../shared/data/psb] [--out docs/img]
"""
import argparse
import pathlib
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))
import psb_evaluate as pe  # noqa: E402

BUDGETS = [0, 100, 400, 1600, -1]
ENGINES = {"default": {}, "pure flow": {"search_width": 0, "fidelity": 0}}


def model_rows(native, psb, model):
    V, F = native.read_mesh(str(psb / "off" / f"{model}.off"))
    _, pairs = pe.edges_and_faces(F)
    truths = pe.human_segmentations(psb, model)
    labels = {name: np.loadtxt(psb / "seg" / name / f"{model}.seg", dtype=np.int32) for name in pe.AUTOMATIC}
    labels["human0_displaced"] = pe.displace(pairs, truths[0], np.random.default_rng(model))
    labels["human0_displaced_other"] = pe.displace(pairs, truths[0], np.random.default_rng(model), other_side=True)
    labels["human0"] = truths[0]
    rows = []
    for name in pe.INPUTS:
        cd_in = pe.scores(native, V, F, labels[name], truths)["CD"]
        for engine, options in ENGINES.items():
            for budget in BUDGETS:
                out = native.refine(V, F, labels[name], max_steps=budget, **options)
                rows.append((name, engine, budget, cd_in, pe.scores(native, V, F, out["face_labels"], truths)["CD"],
                             out["report"]["steps"]))
    print(f"model {model} done", flush=True)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--psb", default=str(pe.DEFAULT_PSB))
    parser.add_argument("--out", default=str(ROOT.parent / "docs" / "img"))
    args = parser.parse_args()
    import _segrefine as native
    psb = pathlib.Path(args.psb)
    ids = pe.model_ids(psb)[::8]
    with ThreadPoolExecutor(2) as pool:  # refine releases the GIL
        rows = [r for rows in pool.map(lambda m: model_rows(native, psb, m), ids) for r in rows]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(pe.INPUTS), figsize=(4 * len(pe.INPUTS), 3.6), sharey=False)
    print("input                   engine      " + "  ".join(f"{'auto' if b < 0 else b:>6}" for b in BUDGETS)
          + "   CD in   mean steps (auto)")
    for ax, name in zip(axes, pe.INPUTS):
        for engine, style in zip(ENGINES, ("-o", "--s")):
            cd = []
            for budget in BUDGETS:
                values = [r[4] for r in rows if r[0] == name and r[1] == engine and r[2] == budget and r[4] == r[4]]
                cd.append(np.mean(values))
            auto_steps = np.mean([r[5] for r in rows if r[0] == name and r[1] == engine and r[2] == -1])
            cd_in = np.mean([r[3] for r in rows if r[0] == name and r[1] == engine and r[2] == 0 and r[4] == r[4]])
            print(f"{name:22s}  {engine:10s}  " + "  ".join(f"{c:6.3f}" for c in cd) + f"   {cd_in:.3f}   {auto_steps:.0f}")
            x = [b if b > 0 else 25 for b in BUDGETS[:-1]] + [auto_steps]
            ax.plot(x[:-1], cd[:-1], style, label=engine, ms=3)
            ax.plot([x[-1]], [cd[-1]], style[-1], ms=8, mfc="none", color=ax.lines[-1].get_color())
        ax.axhline(cd_in, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("step budget (25 = budget 0; large marker: automatic, at its mean steps)", fontsize=7)
    axes[0].set_ylabel("mean CD (5 models)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    out = pathlib.Path(args.out) / "cd_vs_steps.png"
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
