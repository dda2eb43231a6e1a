"""segrefine.batch against a Dask cluster started as separate processes (`dask scheduler`, two `dask worker`) on
127.0.0.1 only: one worker is killed mid-batch and the batch still completes, each row refined once."""
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

from batch_fixtures import ENV, read_summary, write_dataset, BATCH

ROWS = 10
pytestmark = pytest.mark.skipif(shutil.which("dask") is None, reason="the dask command (python3-distributed)")


def wait_for(condition, seconds, what):
    deadline = time.monotonic() + seconds
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


def group_pids(group):
    """The live processes of a process group (a `dask worker` is a nanny and its worker process)."""
    pids = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group:
            pids.add(int(stat.parent.name))
    return pids


@pytest.fixture
def spawn(tmp_path):
    """Starts a command in its own process group, logging to tmp_path; every group is killed at the end."""
    started = []

    def start(name, *command):
        log = open(tmp_path / f"{name}.log", "w")
        started.append(subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=ENV, cwd=tmp_path,
                                        start_new_session=True))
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
