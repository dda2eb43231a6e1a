"""Speed and memory of the refinement engine (`_segrefine.refine`): per-step cost against band size, total time and
peak memory from 5K to 1M vertices, step / bare-product ratio, band-versus-mesh scaling, a PSB mesh, and fans (a
vertex of high valence).

    nice /usr/bin/python3 bench/refine_speed.py [--build build] [--out docs/img] [--skip-1m] [--parts ...]

Test shape: a torus with square cells (nv around the tube, nu = 4 nv around the big circle) whose tube radius has
two concave waists (at u = 0 and u = pi); segment 1 is the half between them, its two boundaries start 3 rings past
each waist and are jagged by up to +-2 rings per tube column (fixed seed). The concavity flow carries both to the
waists. The band therefore grows with nv (tube circumference) and not with nu (torus length), which is how the
"band, not mesh" part varies the mesh at a fixed band.

Every number comes from the engine's own report (`report.seconds`, CPU time of the engine's thread):
per step = seconds.steps / steps; reinitialisation = seconds.reinitialise / reinitialisations; period = the
per-period bookkeeping (curve extraction, motion and energy) per period; bare = seconds.bare_product, one pass of
the band operators (flux then divergence, one sparse product each per phase), measured once per period on that
period's bands and averaged over the steps. Ratios are taken within one run. 'cpu' is the whole call
(time.process_time) and 'busy' = CPU / wall. Sizes run in their own processes, so ru_maxrss is that size's peak.
"""
import argparse
import json
import pathlib
import resource
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
import meshes  # noqa: E402
PSB = pathlib.Path("/work/shared/data/psb")
PAPER_STEP = {1410: 5.4e-3, 3135: 14.8e-3}  # paper: seconds per step for these band sizes
PAPER_FMM = {1410: 50e-3, 3135: 130e-3}  # paper: fast marching (reinitialisation)


def waisted_torus(nv, nu=None, r0=0.5, depth=0.35, width=0.35, seed=0, offset_rings=3, jag_rings=2):
    """(V, F, face_labels) of the test shape described in the module docstring."""
    h = 2 * np.pi * r0 / nv
    nu = nu or 4 * nv
    R = nu * h / (2 * np.pi)
    L = 2 * np.pi * R
    U, W = np.meshgrid(2 * np.pi * np.arange(nu) / nu, 2 * np.pi * np.arange(nv) / nv, indexing="ij")
    s = R * U
    d0, d1 = np.minimum(s, L - s), np.abs(s - L / 2)
    r = r0 * (1 - depth * (np.exp(-(d0 / width) ** 2) + np.exp(-(d1 / width) ** 2)))
    V = np.column_stack([((R + r * np.cos(W)) * np.cos(U)).ravel(), ((R + r * np.cos(W)) * np.sin(U)).ravel(),
                         (r * np.sin(W)).ravel()])
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a, b = (i * nv + j).ravel(), (((i + 1) % nu) * nv + j).ravel()
    c, d = (i * nv + (j + 1) % nv).ravel(), (((i + 1) % nu) * nv + (j + 1) % nv).ravel()
    F = np.vstack([np.column_stack([a, b, d]), np.column_stack([a, d, c])]).astype(np.int32)
    if np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() < 0:
        F = F[:, [0, 2, 1]]
    jag = np.random.default_rng(seed).integers(-jag_rings, jag_rings + 1, size=(2, nv))
    fi, fj = np.tile(i.ravel(), 2), np.tile(j.ravel(), 2)
    labels = ((fi >= offset_rings + jag[0][fj]) & (fi < nu // 2 + offset_rings + jag[1][fj])).astype(np.int32)
    return V, F, labels


def import_module(build):
    sys.path.insert(0, str(pathlib.Path(build).resolve()))
    import _segrefine
    return _segrefine


def peak_bytes():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: KiB


def summary(report, wall=None):
    s = report["seconds"]
    periods = max(1, report["reinitialisations"] + 1)  # the last period ends without a reinitialisation
    out = dict(steps=report["steps"], max_steps=report["max_steps"], converged=report["converged"], reason=report["reason"],
               band=report["band_size"], max_band=report["max_band_size"],
               step=s["steps"] / max(1, report["steps"]), bare=s["bare_product"],
               reinit=s["reinitialise"] / max(1, report["reinitialisations"]), period=s["periods"] / periods,
               reinitialisations=report["reinitialisations"], rebuilds=report["band_rebuilds"],
               seconds={k: float(v) for k, v in s.items()})
    out["ratio"] = out["step"] / out["bare"] if out["bare"] > 0 else float("nan")
    if wall is not None:
        out["wall"] = wall
    return out


def run(sr, V, F, labels, **options):
    """One refine; the bare-product yardstick is measured unless measure_bare_product=False (its assembly adds to
    cpu, not to the report's seconds)."""
    start, start_cpu = time.perf_counter(), time.process_time()
    result = sr.detail.refine(V, F, labels, **{"measure_bare_product": True, **options})
    out = summary(result["report"], time.perf_counter() - start)
    # busy = cpu / wall is how much of the wall time the process actually ran.
    out["cpu"] = time.process_time() - start_cpu
    out["busy"] = min(1.0, out["cpu"] / out["wall"])
    return out


def best(runs, key="step"):
    return min(runs, key=lambda r: r[key])


# ---------------------------------------------------------------------------------------------------------------
# Child process: one size, one scheme, to converge (or the cap); peak memory of this process.
def child(args):
    sr = import_module(args.build)
    spec = json.loads(args.one)
    V, F, labels = waisted_torus(spec["nv"], spec.get("nu"))
    baseline = peak_bytes()
    out = run(sr, V, F, labels, scheme=spec["scheme"], max_steps=spec["max_steps"])
    out.update(vertices=len(V), peak=peak_bytes(), baseline=baseline)
    print(json.dumps(out))


def in_child(args, **spec):
    cmd = [sys.executable, __file__, "--build", args.build, "--one", json.dumps(spec)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.splitlines()[-1])


def ms(x):
    return f"{1e3 * x:.3g}"


# ---------------------------------------------------------------------------------------------------------------
def part_band(sr, args):
    """Per-step cost against band size: tube resolution nv and band_rings varied; fixed step counts."""
    print("\n## Per step against band size (torus, nu = 4 nv; explicit 200 steps, semi-implicit 60; best of "
          f"{args.repeats})")
    print(f"{'nv':>4} {'vertices':>8} {'rings':>5} {'band':>6} | {'expl ms/step':>12} {'bare ms':>8} {'ratio':>6} | "
          f"{'semi ms/step':>12} {'ratio':>6} | {'reinit ms':>9} {'period ms':>9}")
    rows = []
    for nv in args.band_nv:
        V, F, labels = waisted_torus(nv)
        for rings in args.rings:
            ex = best([run(sr, V, F, labels, scheme="explicit", band_rings=rings, max_steps=200)
                       for _ in range(args.repeats)])
            si = best([run(sr, V, F, labels, scheme="semi_implicit", band_rings=rings, max_steps=60)
                       for _ in range(args.repeats)])
            row = dict(nv=nv, vertices=len(V), rings=rings, explicit=ex, semi_implicit=si)
            rows.append(row)
            print(f"{nv:>4} {len(V):>8} {rings:>5} {ex['band']:>6} | {ms(ex['step']):>12} {ms(ex['bare']):>8} "
                  f"{ex['ratio']:>6.1f} | {ms(si['step']):>12} {si['ratio']:>6.1f} | {ms(ex['reinit']):>9} "
                  f"{ms(ex['period']):>9}")
    print("paper: band 1410 -> 5.4 ms/step, fast marching 50 ms; band 3135 -> 14.8 ms/step, fast marching 130 ms")
    return rows


def part_sizes(args):
    """Total time to converge (or the cap) and peak memory, each size and scheme in its own process."""
    print("\n## Total time and memory by mesh size (each run in its own process)")
    print(f"{'vertices':>9} {'scheme':>13} {'steps':>5} {'end':>10} {'band':>6} | {'total s':>7} {'precomp':>7} "
          f"{'steps s':>7} {'reinit s':>8} {'period s':>8} {'output':>6} {'cpu s':>6} {'busy':>4} | {'ms/step':>7} {'ratio':>6} | "
          f"{'peak B/v':>8} {'growth B/v':>10} {'peak MiB':>8}")
    rows = []
    for nv in args.sizes_nv:
        for scheme in ("explicit", "semi_implicit"):
            cap = args.cap_1m if nv >= 400 else -1
            r = in_child(args, nv=nv, scheme=scheme, max_steps=cap)
            r.update(nv=nv, scheme=scheme, cap=cap)
            rows.append(r)
            s = r["seconds"]
            end = r["reason"] if r["converged"] else f"cap {r['max_steps']}"
            print(f"{r['vertices']:>9} {scheme:>13} {r['steps']:>5} {end:>10} {r['max_band']:>6} | {s['total']:>7.2f} "
                  f"{s['precompute']:>7.2f} {s['steps']:>7.2f} {s['reinitialise']:>8.2f} {s['periods']:>8.2f} "
                  f"{s['output']:>6.2f} {r['cpu']:>6.2f} {r['busy']:>4.2f} | {ms(r['step']):>7} {r['ratio']:>6.1f} | {r['peak'] / r['vertices']:>8.0f} "
                  f"{(r['peak'] - r['baseline']) / r['vertices']:>10.0f} {r['peak'] / 2**20:>8.0f}")
    return rows


def part_mesh(sr, args):
    """Same band (nv fixed), growing mesh (nu grows): per-step, reinitialisation and per-period costs."""
    nv = args.mesh_nv
    print(f"\n## Same band, growing mesh (nv = {nv}, nu varied; explicit 200 steps / semi-implicit 60, best of "
          f"{args.repeats} below 300K vertices)")
    print(f"{'vertices':>9} {'band':>6} | {'expl ms/step':>12} {'semi ms/step':>12} | {'reinit ms':>9} "
          f"{'period ms':>9} {'period/step':>11} | {'precompute s':>12}")
    rows = []
    for nu in args.mesh_nu:
        V, F, labels = waisted_torus(nv, nu)
        repeats = args.repeats if len(V) < 300_000 else 1
        ex = best([run(sr, V, F, labels, scheme="explicit", max_steps=200) for _ in range(repeats)])
        si = best([run(sr, V, F, labels, scheme="semi_implicit", max_steps=60) for _ in range(repeats)])
        rows.append(dict(nu=nu, vertices=len(V), explicit=ex, semi_implicit=si))
        print(f"{len(V):>9} {ex['band']:>6} | {ms(ex['step']):>12} {ms(si['step']):>12} | {ms(ex['reinit']):>9} "
              f"{ms(ex['period']):>9} {ex['period'] / ex['step']:>11.1f} | {ex['seconds']['precompute']:>12.2f}")
    return rows


def part_fan(sr, args):
    """Fans: the cost at a vertex of high valence (topology, fits, face links, search) against the fan's size."""
    print(f"\n## Fans cut through their centre (default options, best of {args.repeats} CPU time)")
    print(f"{'fan':>6} {'faces':>7} {'steps':>5} {'end':>10} | {'total s':>7} {'precompute s':>12} {'search s':>8} "
          f"{'flow s':>6}")
    rows = []
    for n in args.fan:
        V, F, labels = meshes.fan(n)
        r = best([run(sr, V, F, labels, measure_bare_product=False) for _ in range(args.repeats)], key="cpu")
        s = r["seconds"]
        rows.append(dict(fan=n, faces=len(F), **r))
        print(f"{n:>6} {len(F):>7} {r['steps']:>5} {r['reason']:>10} | {s['total']:>7.2f} {s['precompute']:>12.2f} "
              f"{s['search']:>8.2f} {s['flow']:>6.2f}")
    return rows


def read_seg(path):
    return np.loadtxt(path, dtype=np.int64).astype(np.int32)


def part_psb(sr, args):
    print("\n## PSB meshes refined from their SDF segmentation (CGAL_SDF_k5_l0.26), best of "
          f"{args.repeats} CPU time, precompute included (file reading excluded); the breakdown is the report's CPU seconds")
    rows = []
    seg_dir = PSB / "seg" / "CGAL_SDF_k5_l0.26"
    for mid in args.psb:
        off, seg = PSB / "off" / f"{mid}.off", seg_dir / f"{mid}.seg"
        if not (off.exists() and seg.exists()):
            print(f"  {mid}: skipped (no {off} or {seg})")
            continue
        start = time.perf_counter()
        V, F = sr.read_mesh(str(off))
        read_s = time.perf_counter() - start
        labels = read_seg(seg)
        for scheme in ("explicit", "semi_implicit"):
            r = best([run(sr, V, F, labels, scheme=scheme, max_steps=args.psb_cap, measure_bare_product=False)
                      for _ in range(args.repeats)], key="cpu")
            r.update(id=mid, vertices=len(V), scheme=scheme, segments=len(np.unique(labels)), read=read_s)
            rows.append(r)
            s = r["seconds"]
            end = r["reason"] if r["converged"] else "step cap"
            print(f"  {mid:>4} {len(V):>6} v {r['segments']:>2} seg {scheme:>13}: cpu {r['cpu']:.3f} s, wall {r['wall']:.3f} s (total "
                  f"{s['total']:.3f}: precompute {s['precompute']:.3f}, steps {s['steps']:.3f}, reinitialise "
                  f"{s['reinitialise']:.3f}, periods {s['periods']:.3f}, output {s['output']:.3f}); {r['steps']} steps,"
                  f" {end}, band {r['max_band']}, {ms(r['step'])} ms/step; read {read_s:.2f} s")
    print("  target: < 0.5 s (paper: 15-30 s)")
    return rows


def plot(results, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    band = results.get("band", [])
    if band:
        for scheme, marker in (("explicit", "o"), ("semi_implicit", "s")):
            x = [r[scheme]["band"] for r in band]
            ax.loglog(x, [1e3 * r[scheme]["step"] for r in band], marker, label=f"ours, {scheme} step")
        ax.loglog([r["explicit"]["band"] for r in band], [1e3 * r["explicit"]["reinit"] for r in band], "^",
                  label="ours, reinitialisation (fast marching)")
        ax.loglog([r["explicit"]["band"] for r in band], [1e3 * r["explicit"]["bare"] for r in band], "x",
                  label="ours, bare band product")
        ax.loglog(list(PAPER_STEP), [1e3 * v for v in PAPER_STEP.values()], "k*-", ms=10, label="paper, step")
        ax.loglog(list(PAPER_FMM), [1e3 * v for v in PAPER_FMM.values()], "kP--", ms=9, label="paper, fast marching")
        ax.set_xlabel("band size (vertices)")
        ax.set_ylabel("ms")
        ax.set_title("cost against band size")
        ax.legend(fontsize=7)
    ax = axes[1]
    mesh = results.get("mesh", [])
    if mesh:
        x = [r["vertices"] for r in mesh]
        ax.semilogx(x, [1e3 * r["explicit"]["step"] for r in mesh], "o-", label="explicit step")
        ax.semilogx(x, [1e3 * r["semi_implicit"]["step"] for r in mesh], "s-", label="semi-implicit step")
        ax.semilogx(x, [1e3 * r["explicit"]["reinit"] for r in mesh], "^-", label="reinitialisation")
        ax.semilogx(x, [1e3 * r["explicit"]["period"] for r in mesh], "v-", label="period bookkeeping")
        ax.set_yscale("log")
        ax.set_xlabel("mesh vertices (band fixed at %d)" % mesh[0]["explicit"]["band"])
        ax.set_ylabel("ms per call")
        ax.set_title("same band, growing mesh")
        ax.legend(fontsize=7)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "refine_speed.png", dpi=110)
    print(f"\nplot: {out / 'refine_speed.png'}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=str(ROOT / "build"), help="build directory holding _segrefine")
    parser.add_argument("--out", default=str(ROOT / "docs" / "img"), help="directory of the plot")
    parser.add_argument("--parts", nargs="+", default=["band", "sizes", "mesh", "psb", "fan"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--band-nv", type=int, nargs="+", default=[36, 72, 120])
    parser.add_argument("--rings", type=int, nargs="+", default=[4, 7, 10])
    parser.add_argument("--sizes-nv", type=int, nargs="+", default=[36, 72, 160, 500],
                        help="tube resolutions: 5K, 21K, 102K, 1M vertices")
    parser.add_argument("--cap-1m", type=int, default=-1, help="step cap at 1M vertices (-1 = automatic)")
    parser.add_argument("--skip-1m", action="store_true")
    parser.add_argument("--mesh-nv", type=int, default=72)
    parser.add_argument("--mesh-nu", type=int, nargs="+", default=[288, 1152, 4608, 13888])
    parser.add_argument("--psb", nargs="+", default=["102", "282"], help="PSB ids (about 16K and 24K vertices)")
    parser.add_argument("--psb-cap", type=int, default=-1, help="max_steps for the PSB meshes (-1 = automatic)")
    parser.add_argument("--fan", type=int, nargs="+", default=[5000, 20000], help="faces around the fans' centres")
    parser.add_argument("--json", help="also write the results here")
    parser.add_argument("--one", help=argparse.SUPPRESS)  # internal: one size in this process
    args = parser.parse_args()
    if args.one is not None:
        child(args)
        return
    if args.skip_1m:
        args.sizes_nv = [n for n in args.sizes_nv if n < 400]
        args.mesh_nu = [n for n in args.mesh_nu if n * args.mesh_nv < 400_000]
    sr = import_module(args.build)
    results = {}
    # First, while this process is small: Linux carries ru_maxrss across fork and exec, so a child started after
    # the 1M-vertex mesh part would report this process's peak as its own.
    if "sizes" in args.parts:
        results["sizes"] = part_sizes(args)
    if "band" in args.parts:
        results["band"] = part_band(sr, args)
    if "mesh" in args.parts:
        results["mesh"] = part_mesh(sr, args)
    if "psb" in args.parts:
        results["psb"] = part_psb(sr, args)
    if "fan" in args.parts:
        results["fan"] = part_fan(sr, args)
    if "band" in args.parts or "mesh" in args.parts:
        plot(results, pathlib.Path(args.out))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
