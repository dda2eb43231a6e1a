"""Refines every row of a manifest on a Dask cluster.

    python -m segrefine.batch MANIFEST --out DIR [--workers N | --scheduler tcp://HOST:PORT] [refine options]
    python -m segrefine.batch psb-manifest FOLDER --segmentation NAME --out MANIFEST

Per row DIR gets <name>.seg, <name>.curves.obj and <name>.report.json (the core's report, the row's inputs, wall
seconds and, with references, the mean Princeton scores), or <name>.failed.json with the reason; then
DIR/summary.csv. Rows complete from an earlier run with the same inputs are skipped, and so are rows that failed
with the same inputs unless --retry-failed. Exit status: 0 every row done, 1 some failed, 2 bad
arguments or an unreachable scheduler.
"""
import argparse
import contextlib
import logging
import os
import sys
import time
import uuid
from pathlib import Path

from .manifest import ManifestError, psb_manifest, read_manifest
from .options import add_option_flags, given_options
from .outputs import RowFiles, read_record, remove_temporaries, write_json
from .row import refine_row
from .summary import summary_row, table, write_summary


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="python -m segrefine.batch", description=__doc__.split("\n\n")[0],
                                     epilog="python -m segrefine.batch psb-manifest --help: a manifest for a "
                                            "Princeton-Segmentation-Benchmark-style folder")
    parser.add_argument("manifest", metavar="MANIFEST", help="CSV: mesh, labels[, truth][, name][, options...]")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)), metavar="N",
                       help="LocalCluster worker processes, one thread each (default: the usable cores, %(default)s)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler instead")
    parser.add_argument("--retries", type=int, default=2, metavar="K",
                        help="re-runs of a row whose worker dies or whose outputs fail to write, before the row "
                             "fails (default %(default)s; a --scheduler's own allowed-failures counts the deaths)")
    parser.add_argument("--retry-failed", action="store_true", help="run rows that failed before with the same "
                                                                     "inputs again")
    add_option_flags(parser)
    args = parser.parse_args(argv)
    if args.workers < 1 or args.retries < 0:
        parser.error("--workers must be at least 1 and --retries at least 0")
    return args


def plan(rows, out_dir, retry_failed):
    """The outcomes kept from an earlier run ({index: report or failure record}) and the indices of rows to run."""
    earlier, pending = {}, []
    for i, row in enumerate(rows):
        files = RowFiles(out_dir, row.name)
        outcome = read_record(files.report, row.inputs)
        if outcome is None and not retry_failed:
            outcome = read_record(files.failure, row.inputs)
        if outcome is None:
            files.report.unlink(missing_ok=True)  # made from other inputs: the row is not complete
            pending.append(i)
        else:
            earlier[i] = outcome
    return earlier, pending


class ClusterError(RuntimeError):
    """The scheduler given cannot be reached."""


def cluster_client(args, stack):
    """A dask.distributed Client on --scheduler, or on a LocalCluster of --workers single-threaded processes (the
    core releases the GIL, but one thread per process keeps a crash or memory blow-up to one row)."""
    import dask
    from distributed import Client, LocalCluster
    if args.scheduler:
        try:
            return stack.enter_context(Client(args.scheduler, timeout="30s"))
        except (OSError, ValueError) as e:
            raise ClusterError(f"cannot connect to the scheduler {args.scheduler}: {e}") from None
    dask.config.set({"distributed.scheduler.allowed-failures": args.retries})
    cluster = stack.enter_context(LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                               dashboard_address=None, silence_logs=logging.ERROR))
    return stack.enter_context(Client(cluster))


def failure_reason(error):
    """Why a row's task failed on the cluster (its own failures come back as {"failed": reason})."""
    from distributed import KilledWorker
    if isinstance(error, KilledWorker):
        return "the worker running it died each time it was tried (a crash or out of memory)"
    return f"{type(error).__name__}: {error}"


def run(rows, pending, out_dir, args, on_outcome):
    """Submits the pending rows and calls on_outcome(index, outcome) as each finishes, with a progress bar."""
    from distributed import as_completed
    from tqdm import tqdm
    with contextlib.ExitStack() as stack:
        client = cluster_client(args, stack)
        batch = uuid.uuid4().hex[:8]
        futures = {client.submit(refine_row, rows[i], str(out_dir), key=f"segrefine-{rows[i].name}-{batch}",
                                 retries=args.retries, pure=False): i for i in pending}
        with tqdm(total=len(rows), initial=len(rows) - len(pending), unit="row", desc="refine", disable=None,
                  dynamic_ncols=True) as bar:
            for future in as_completed(futures):
                i = futures[future]
                try:
                    outcome = future.result()
                except Exception as e:
                    outcome = {"failed": failure_reason(e)}
                if "failed" in outcome:
                    bar.write(f"failed: {rows[i].name} (manifest line {rows[i].line}): {outcome['failed']}")
                on_outcome(i, outcome)
                bar.update()


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["psb-manifest"]:
        return psb_main(argv[1:])
    args = parse_args(argv)
    out_dir = Path(args.out).resolve()
    try:
        rows = read_manifest(args.manifest, given_options(args))
        out_dir.mkdir(parents=True, exist_ok=True)
    except (ManifestError, OSError) as e:
        print(f"segrefine.batch: {e}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    outcomes, pending = plan(rows, out_dir, args.retry_failed)
    resumed = set(outcomes)

    def record(i, outcome):
        files = RowFiles(out_dir, rows[i].name)
        if "failed" in outcome:
            write_json(files.failure, {**outcome, "batch": {"inputs": rows[i].inputs}})
        else:
            files.failure.unlink(missing_ok=True)
        outcomes[i] = outcome

    if pending:
        try:
            run(rows, pending, out_dir, args, record)
        except ClusterError as e:
            print(f"segrefine.batch: {e}", file=sys.stderr)
            return 2
    remove_temporaries(out_dir)
    entries = [summary_row(row, outcomes[i], i in resumed) for i, row in enumerate(rows)]
    write_summary(out_dir / "summary.csv", entries)
    print(table(entries, time.perf_counter() - start))
    return 1 if any(e["status"] == "failed" for e in entries) else 0


def psb_main(argv):
    parser = argparse.ArgumentParser(prog="python -m segrefine.batch psb-manifest",
                                     description="Writes a manifest for a PSB-style folder: off/<id>.off, "
                                                 "seg/<segmentation>/<id>.seg, references seg/Benchmark/<id>/")
    parser.add_argument("folder", metavar="FOLDER")
    parser.add_argument("--segmentation", required=True, metavar="NAME",
                        help="the folder under seg/ with the segmentations to refine, e.g. CGAL_SDF_k5_l0.26")
    parser.add_argument("--out", required=True, metavar="MANIFEST", help="the manifest to write")
    args = parser.parse_args(argv)
    try:
        count = psb_manifest(args.folder, args.segmentation, args.out)
    except (ManifestError, OSError) as e:
        print(f"segrefine.batch psb-manifest: {e}", file=sys.stderr)
        return 2
    print(f"{args.out}: {count} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
