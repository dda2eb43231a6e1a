"""segrefine.batch when workers die: against a Dask cluster started as separate processes (`dask scheduler`, two
`dask worker`) on 127.0.0.1 only, one worker is killed mid-batch and the batch still completes, each row refined
once; on a LocalCluster without retries, the rows of a killed worker become failed rows, re-run by --retry-failed."""
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

from batch_fixtures import BATCH, ENV, read_summary, run_batch, write_dataset

ROWS = 10
pytestmark = pytest.mark.skipif(shutil.which("dask") is None, reason="needs the dask command of python3-distributed, which scripts/setup.sh installs")


def wait_for(condition, seconds, what):
    deadline = time.monotonic() + seconds
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


def processes(field, value):
    """The live processes whose /proc stat field (after the name: 1 parent, 2 process group) has `value`."""
    pids = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[field]) == value:
            pids.add(int(stat.parent.name))
    return pids


def group_pids(group):
    """The processes of a process group (a `dask worker` is a nanny and its worker process)."""
    return processes(2, group)


def spawned_workers(parent):
    """A LocalCluster's worker processes: the children its nannies spawned (multiprocessing's spawn_main)."""
    def spawned(pid):
        try:
            return b"spawn_main" in Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            return False
    return {pid for pid in processes(1, parent) if spawned(pid)}


@pytest.fixture
def spawn(tmp_path):
    """Starts a command in its own process group, logging to tmp_path; every group is killed at the end."""
    started = []

    def start(name, *command):
        log = open(tmp_path / f"{name}.log", "w")
        started.append(subprocess.Popen([str(c) for c in command], stdout=log, stderr=subprocess.STDOUT, env=ENV,
                                        cwd=tmp_path, start_new_session=True))
        return started[-1]
    yield start
    for process in started:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def worker_pid(report_path):
    return int(json.loads(report_path.read_text())["batch"]["worker"].rsplit(":", 1)[1])


def test_batch_survives_a_killed_worker(tmp_path, spawn):
    manifest = write_dataset(tmp_path / "data", ROWS, level=5)  # rows of about half a second
    out, address_file = tmp_path / "out", tmp_path / "scheduler.json"
    spawn("scheduler", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address",
          "127.0.0.1:0", "--scheduler-file", address_file)
    wait_for(address_file.exists, 30, "the scheduler")
    workers = [spawn(f"worker{k}", "dask", "worker", "--scheduler-file", address_file, "--host", "127.0.0.1",
                     "--nthreads", "1", "--no-dashboard", "--local-directory", tmp_path / f"worker{k}")
               for k in range(2)]
    address = json.loads(address_file.read_text())["address"]
    assert address.startswith("tcp://127.0.0.1:")
    batch = spawn("batch", *BATCH, manifest, "--out", out, "--scheduler", address)

    # Kill the first worker (nanny and worker process) once it has finished a row and taken the next.
    victim = workers[0]
    victim_pids = set()

    def victim_has_finished_a_row():
        assert batch.poll() is None, (tmp_path / "batch.log").read_text()
        victim_pids.update(group_pids(victim.pid))
        return any(worker_pid(r) in victim_pids for r in out.glob("*.report.json"))
    wait_for(victim_has_finished_a_row, 60, "a row done by the first worker")
    os.killpg(victim.pid, signal.SIGKILL)
    killed_at = time.time()
    done_before = len(list(out.glob("*.report.json")))

    assert batch.wait(timeout=120) == 0, (tmp_path / "batch.log").read_text()
    assert done_before < ROWS, "the batch ended before the kill: nothing was left to re-run"
    summary = read_summary(out)
    assert sorted(r["name"] for r in summary) == sorted(f"blob{i}" for i in range(ROWS))
    assert all(r["status"] == "done" and r["resumed"] == "0" for r in summary)
    reports = sorted(out.glob("*.report.json"))
    assert len(reports) == ROWS and not list(out.glob("*.tmp-*"))
    survivor_pids = group_pids(workers[1].pid)
    for report in reports:
        pid = worker_pid(report)
        if report.stat().st_mtime > killed_at:
            assert pid in survivor_pids  # every row finished after the kill, the killed one's included
        else:
            assert pid in victim_pids | survivor_pids


def test_rows_of_a_killed_local_worker_fail_and_retry_failed_reruns_them(tmp_path, spawn):
    manifest = write_dataset(tmp_path / "data", 6, level=5)
    out = tmp_path / "out"
    batch = spawn("batch", *BATCH, manifest, "--out", out, "--workers", 1, "--retries", 0)

    def a_row_done():
        assert batch.poll() is None, (tmp_path / "batch.log").read_text()
        return any(out.glob("*.report.json")) and spawned_workers(batch.pid)
    wait_for(a_row_done, 60, "a first row done")
    for pid in spawned_workers(batch.pid):  # the worker, busy with the next row; its nanny starts another
        os.kill(pid, signal.SIGKILL)
    assert batch.wait(timeout=120) == 1
    log = (tmp_path / "batch.log").read_text()
    summary = read_summary(out)
    failed = [r for r in summary if r["status"] == "failed"]
    assert failed and len(failed) < len(summary), log
    for row in failed:
        assert row["reason"] == "the worker running it died each time it was tried (a crash or out of memory)"
        assert f"failed: {row['name']} (manifest line {row['line']}): {row['reason']}" in log
        assert not (out / f"{row['name']}.report.json").exists()
    assert all(r["status"] == "done" for r in summary if r not in failed)

    rerun = run_batch(manifest, "--out", out, "--workers", 1, "--retry-failed")
    assert rerun.returncode == 0, rerun.stdout + rerun.stderr
    assert f"{len(failed)} of 6 rows run" in rerun.stdout
    assert all(r["status"] == "done" for r in read_summary(out))
    assert not list(out.glob("*.failed.json"))
