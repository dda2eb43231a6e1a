"""A row's files under the output folder. Every file is written to a temporary name and renamed into place, so a
reader (or a re-run) sees a whole file or none; the report is written last and marks the row complete."""
import json
import os
import socket
from pathlib import Path

TEMPORARY = ".tmp-"  # infix of files being written: <file>.tmp-<host>-<pid>


class RowFiles:
    def __init__(self, out_dir, name):
        out_dir = Path(out_dir)
        self.labels = out_dir / f"{name}.seg"
        self.curves = out_dir / f"{name}.curves.obj"
        self.report = out_dir / f"{name}.report.json"  # written last: its presence means the row is complete
        self.failure = out_dir / f"{name}.failed.json"


def write_atomically(path, write):
    """Calls write(temporary_path), then renames the temporary file to `path`."""
    temporary = Path(f"{path}{TEMPORARY}{socket.gethostname()}-{os.getpid()}")
    try:
        write(str(temporary))
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def write_json(path, data):
    def dump(temporary):
        with open(temporary, "w") as f:
            json.dump(data, f, indent=1)
            f.write("\n")
    write_atomically(path, dump)


def read_record(path, inputs):
    """The JSON record at `path` if it exists and was made from `inputs` (a row's fingerprint), else None."""
    try:
        record = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return record if record.get("batch", {}).get("inputs") == inputs else None


def remove_temporaries(out_dir):
    """Deletes what killed workers left half-written (call when no row is running)."""
    for path in Path(out_dir).glob(f"*{TEMPORARY}*"):
        path.unlink(missing_ok=True)
