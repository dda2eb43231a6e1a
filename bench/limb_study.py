"""The generated limb of tests/python/test_refinement_energy.py: a ring boundary 2, 4 or 6 profile edges from the
crease, on the body side (-) or the limb side (+), refined with the default energy and with the paper's pure flow.
Prints steps, how the run ended and the mean distance of the curve to the crease in edges, and draws the limb's
profile near the crease with every start and end ring (docs/img/limb_study.png, or --plot PATH).

    PYTHONPATH=build /usr/bin/python3 bench/limb_study.py [--plot docs/img/limb_study.png] [--resolution 2]
        [--fillet R]

--resolution N refines the profile and the rings around N times (the same shape; the starts stay 2, 4 and 6 of
the finer edges off). --fillet R rounds the crease by a circular arc of radius R (tests/python/meshes.py,
filleted_limb): the crease is then a band, the starts are measured from its ends, and the distance is the curve's
mean distance outside the band (0 inside it).
"""
import argparse
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _segrefine  # noqa: E402
from meshes import filleted_limb, limb  # noqa: E402

ENGINES = (("default", {}), ("pure flow", {"search_width": 0, "fidelity": 0}))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plot", default=str(ROOT / "docs" / "img" / "limb_study.png"))
    parser.add_argument("--resolution", type=int, default=1, help="profile and ring samples times N")
    parser.add_argument("--fillet", type=float, default=0.0, help="radius of the arc rounding the crease")
    args = parser.parse_args()
    samples, around = 260 * args.resolution, 96 * args.resolution
    if args.fillet > 0:
        V, F, band, h = filleted_limb(args.fillet, samples=samples, around=around)
    else:
        V, F, crease, h = limb(samples=samples, around=around)
        band = (crease, crease)
    z = V[F].mean(axis=1)[:, 2]
    runs = []
    print("side  rings  energy        steps  end         distance (edges)")
    for side in (-1, 1):
        for rings in (2, 4, 6):
            labels = (z > band[side > 0] + side * rings * h).astype(np.int32)
            for name, options in ENGINES:
                out = _segrefine.refine(V, F, labels, **options)
                points = np.vstack([c["points"] for c in out["curves"]])
                report = out["report"]
                runs.append((side, rings, name, points, report))
                print(f"{'+' if side > 0 else '-':>4}  {rings:5d}  {name:12s}  {report['steps']:5d}  "
                      f"{report['reason']:10s}  {outside(points[:, 2], band).mean() / h:.2f}")
    plot(V, band, h, runs, args.plot)


def outside(z, band):
    """Distance of each z from the band [low, high] (0 inside it)."""
    return np.maximum(band[0] - z, 0) + np.maximum(z - band[1], 0)


def plot(V, band, h, runs, path):
    """The profile (r against z) near the crease; per run its start ring (open circle) and end ring (filled)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r = np.linalg.norm(V[:, :2], axis=1)
    near = (V[:, 2] > band[0] - 9 * h) & (V[:, 2] < band[1] + 9 * h)
    order = np.argsort(V[near, 2])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (name, _) in zip(axes, ENGINES):
        ax.plot(V[near, 2][order], r[near][order], "-", color="0.6", lw=1)
        for end in sorted(set(band)):
            ax.axvline(end, color="k", lw=0.8)
        for side, rings, engine, points, report in runs:
            if engine != name:
                continue
            y = 0.33 + 0.1 * rings / 6 * side
            start = band[side > 0] + side * rings * h
            end = points[:, 2].mean()
            colour = "tab:blue" if side < 0 else "tab:orange"
            ax.annotate("", xy=(end, y), xytext=(start, y),
                        arrowprops=dict(arrowstyle="->", color=colour, lw=1.2))
            ax.plot([start], [y], "o", mfc="none", color=colour)
            ax.plot([end], [y], "o", color=colour, ms=4)
            ax.text(start, y + 0.006, f"{rings}", fontsize=7, ha="center", color=colour)
        ax.set_title(f"{name}: start ring (open) -> end (filled)", fontsize=9)
        where = f"crease at {band[0]:.3f}" if band[0] == band[1] else f"crease from {band[0]:.3f} to {band[1]:.3f}"
        ax.set_xlabel(f"z ({where}; body side left, limb side right; edge {h:.4f})", fontsize=8)
    axes[0].set_ylabel("radius of the profile / arrow rows")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main()
