"""The paper's Section 5.3 accuracy study of the surface gradient, against the per-face P1 gradient averaged to
vertices (the DEC-style baseline the paper compares with).

f = xy on z = sqrt(1 - (x-.5)^2 - (y-.5)^2) and on z = tanh(9y - 9x) over [0,1]^2, on regular grids and on
unstructured, non-uniform ones (random diagonals, jitter, coordinates warped by t -> t^1.5). The error is the mean
over vertices of |grad - exact surface gradient|; "order" is the log-log slope against the mean edge length h.

    /usr/bin/python3 bench/operator_accuracy.py --out docs/img

finds the module in ./build by itself (or set PYTHONPATH=build, or pass --build DIR).
"""
import argparse
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
import meshes  # noqa: E402

SURFACES = {"sphere_cap": "z = sqrt(1-(x-.5)^2-(y-.5)^2)", "tanh": "z = tanh(9y-9x)"}
KINDS = ["regular", "irregular"]


def import_module(build):
    if build is not None:
        sys.path.insert(0, str(pathlib.Path(build).resolve()))
    try:
        import _segrefine
    except ImportError:
        sys.path.insert(0, str(ROOT / "build"))
        import _segrefine
    return _segrefine


def run_case(module, surface, kind, levels):
    rows = []
    for n in levels:
        h, ours, baseline, interior = meshes.gradient_study_level(module.gradient_operator, surface, kind, n)
        rows.append(dict(n=n, vertices=len(ours), h=h, ours=ours.mean(), baseline=baseline.mean(),
                         ours_interior=ours[interior].mean(), baseline_interior=baseline[interior].mean()))
    return rows


def local_orders(rows, key):
    """Slope between consecutive levels (the first level has none)."""
    h = np.array([r["h"] for r in rows])
    e = np.array([r[key] for r in rows])
    return [float("nan")] + list(np.diff(np.log(e)) / np.diff(np.log(h)))


def print_table(results):
    header = (f"{'surface':<11} {'mesh':<10} {'n':>4} {'verts':>6} {'h':>9} {'err ours':>10} {'err P1':>10} "
              f"{'ord ours':>8} {'ord P1':>7} {'ours<P1':>7} | {'int ours':>10} {'int P1':>10}")
    print(header)
    print("-" * len(header))
    for (surface, kind), rows in results.items():
        order_ours, order_base = local_orders(rows, "ours"), local_orders(rows, "baseline")
        for r, oo, ob in zip(rows, order_ours, order_base):
            print(f"{surface:<11} {kind:<10} {r['n']:>4} {r['vertices']:>6} {r['h']:>9.5f} {r['ours']:>10.3e} "
                  f"{r['baseline']:>10.3e} {oo:>8.2f} {ob:>7.2f} {'yes' if r['ours'] < r['baseline'] else 'NO':>7} | "
                  f"{r['ours_interior']:>10.3e} {r['baseline_interior']:>10.3e}")
        h = [r["h"] for r in rows]
        print(f"{'':<11} {'':<10} fitted order over all levels: ours "
              f"{meshes.convergence_order(h, [r['ours'] for r in rows]):.2f}, P1 "
              f"{meshes.convergence_order(h, [r['baseline'] for r in rows]):.2f}")
    print("int = mean over interior vertices only (boundary vertices excluded)")


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 8.5), sharex=False)
    for ax, ((surface, kind), rows) in zip(axes.ravel(), results.items()):
        h = np.array([r["h"] for r in rows])
        for key, label, style in [("ours", "ours (quadratic fits)", "o-"),
                                  ("baseline", "P1 face gradient, averaged", "s-"),
                                  ("ours_interior", "ours, interior vertices", "o:"),
                                  ("baseline_interior", "P1, interior vertices", "s:")]:
            e = np.array([r[key] for r in rows])
            ax.loglog(h, e, style, label=f"{label} (order {meshes.convergence_order(h, e):.2f})",
                      color="C0" if key.startswith("ours") else "C3", alpha=1.0 if ":" not in style else 0.6)
        e0 = rows[-1]["ours"]
        for order, ls in [(1, "--"), (2, "-.")]:
            ax.loglog(h, e0 * (h / h[-1]) ** order, ls, color="grey", lw=0.8, label=f"h^{order}")
        ax.set_title(f"{SURFACES[surface]}, {kind} mesh", fontsize=10)
        ax.set_xlabel("mean edge length h")
        ax.set_ylabel("mean |grad f - exact|")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Surface gradient of f = xy (paper Section 5.3)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "img"), help="directory for the PNG plot")
    parser.add_argument("--build", default=None, help="build directory holding _segrefine (default: ./build)")
    parser.add_argument("--levels", type=int, nargs="+", default=[8, 16, 32, 64, 128, 256],
                        help="quads per side of each refinement level")
    args = parser.parse_args()
    module = import_module(args.build)
    results = {(s, k): run_case(module, s, k, args.levels) for s in SURFACES for k in KINDS}
    print_table(results)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plot(results, out / "operator_accuracy.png")
    losses = [(s, k, r["n"]) for (s, k), rows in results.items() for r in rows if r["ours"] >= r["baseline"]]
    print("ours beats P1 on every case and level" if not losses else
          "ours does NOT beat P1 at: " + ", ".join(f"{s}/{k}/n={n}" for s, k, n in losses))
    print(f"plot: {out / 'operator_accuracy.png'}")


if __name__ == "__main__":
    main()
