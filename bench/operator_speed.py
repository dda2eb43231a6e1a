"""Build time, apply time and peak memory of the gradient and divergence operators at about 10K, 100K and 1M
vertices (jittered grids lifted onto a wavy height field: every interior vertex gets a quadratic 1-ring fit).

    /usr/bin/python3 bench/operator_speed.py [--sizes 100 316 1000] [--build build] [--entry local_fit_info]

Each size runs in its own process, so ru_maxrss is that size's peak. "build" is one call of --entry:
_segrefine.gradient_operator by default (validation, topology, normals, fits, the gradient, and the copy to scipy;
builds before 2026-12-13 assembled the divergence too), or local_fit_info (the curvature-only build since then, both
operators before). "apply" is a scipy CSR product, single thread, best of several repeats (gradient_operator only). Times are CPU time of this process
(time.process_time), which a machine shared with other jobs inflates less than wall time; both are single-threaded.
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


def peak_bytes():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return min(times)


def measure(n, build, entry):
    sys.path.insert(0, str(pathlib.Path(build).resolve()))
    import _segrefine

    V, F = meshes.grid(n, rng=np.random.default_rng(0))
    interior = np.all((V[:, :2] > 0) & (V[:, :2] < 1), axis=1)
    V[interior, :2] += 0.3 / n * np.random.default_rng(1).uniform(-1, 1, (interior.sum(), 2))
    V[:, 2] = 0.2 * np.sin(6 * V[:, 0]) * np.cos(5 * V[:, 1])
    vertices = len(V)
    before = peak_bytes()
    start_wall, start = time.perf_counter(), time.process_time()
    G = getattr(_segrefine, entry)(V, F)
    build_seconds, build_wall_seconds = time.process_time() - start, time.perf_counter() - start_wall
    build_peak = peak_bytes()
    built = dict(vertices=vertices, faces=len(F), build_seconds=build_seconds, build_wall_seconds=build_wall_seconds,
                 build_us_per_vertex=1e6 * build_seconds / vertices, mesh_bytes_per_vertex=before / vertices,
                 build_peak_increase_bytes_per_vertex=(build_peak - before) / vertices)
    if entry != "gradient_operator":
        return dict(built, peak_rss_mib=peak_bytes() / 2**20)
    D = _segrefine.divergence_operator(V, F)
    f = np.sin(3 * V[:, 0]) + V[:, 1] * V[:, 2]
    X = G @ f
    repeats = 20 if vertices < 200_000 else 5
    return dict(built, gradient_nnz_per_vertex=G.nnz / vertices, divergence_nnz_per_vertex=D.nnz / vertices,
                apply_gradient_ns_per_vertex=1e9 * best_of(lambda: G @ f, repeats) / vertices,
                apply_divergence_ns_per_vertex=1e9 * best_of(lambda: D @ X, repeats) / vertices,
                peak_rss_mib=peak_bytes() / 2**20)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 316, 1000], help="quads per side")
    parser.add_argument("--build", default=str(ROOT / "build"), help="build directory holding _segrefine")
    parser.add_argument("--entry", default="gradient_operator", choices=["gradient_operator", "local_fit_info"],
                        help="the module call whose build is measured")
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)  # internal: measure one size in this process
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(measure(args.one, args.build, args.entry)))
        return
    print(f"{'vertices':>9} {'build s':>8} {'(wall)':>7} {'build us/v':>10} {'grad ns/v':>9} {'div ns/v':>9} "
          f"{'nnz/v G,D':>10} {'build peak B/v':>14} {'peak RSS MiB':>12}")
    for n in args.sizes:
        out = subprocess.run([sys.executable, __file__, "--one", str(n), "--build", args.build, "--entry", args.entry],
                             check=True, capture_output=True, text=True).stdout
        r = json.loads(out)
        if args.entry != "gradient_operator":
            r.update(apply_gradient_ns_per_vertex=float("nan"), apply_divergence_ns_per_vertex=float("nan"),
                     gradient_nnz_per_vertex=float("nan"), divergence_nnz_per_vertex=float("nan"))
        print(f"{r['vertices']:>9} {r['build_seconds']:>8.3f} {r['build_wall_seconds']:>7.2f} "
              f"{r['build_us_per_vertex']:>10.2f} "
              f"{r['apply_gradient_ns_per_vertex']:>9.1f} {r['apply_divergence_ns_per_vertex']:>9.1f} "
              f"{r['gradient_nnz_per_vertex']:>4.1f},{r['divergence_nnz_per_vertex']:>5.1f} "
              f"{r['build_peak_increase_bytes_per_vertex']:>14.0f} {r['peak_rss_mib']:>12.1f}")


if __name__ == "__main__":
    main()
