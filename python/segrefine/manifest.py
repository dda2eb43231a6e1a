"""The batch manifest: a CSV file with a header row. Columns: `mesh` and `labels` (paths relative to the manifest),
optional `truth` (reference segmentations, `;`-separated), optional `name` (the row's output file stem; default the
mesh's stem) and optional refine-option columns named like refine()'s keywords (an empty cell keeps the default)."""
import csv
import os
from dataclasses import dataclass, field
from pathlib import Path

from .options import SCHEMA, parse_option

PATH_COLUMNS = ("mesh", "labels", "truth")
REQUIRED_COLUMNS = ("mesh", "labels")


class ManifestError(ValueError):
    """A manifest that cannot be run; the message names the file and line."""


@dataclass
class Row:
    line: int                  # the row's line in the manifest (the header is line 1)
    name: str                  # outputs are DIR/<name>.seg, .curves.obj, .report.json
    mesh: str                  # absolute paths
    labels: str
    truth: list = field(default_factory=list)
    options: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)  # what the outputs depend on; a changed input re-runs the row


def input_fingerprint(row):
    """Paths, options and each input file's size and modification time: a report made from other inputs is stale."""
    files = {}
    for path in [row.mesh, row.labels, *row.truth]:
        stat = os.stat(path)
        files[path] = [stat.st_size, stat.st_mtime_ns]
    return {"mesh": row.mesh, "labels": row.labels, "truth": list(row.truth), "options": dict(row.options),
            "files": files}


def _check_name(name, where):
    if not name or name.startswith(".") or os.sep in name or name != name.strip():
        raise ManifestError(f"{where}: '{name}' is not a plain file name for the row's outputs")
    return name


def read_manifest(path, base_options=None):
    """The manifest's rows, each with its options (the row's cells over `base_options`) and input fingerprint.
    Raises ManifestError for unknown columns, missing cells or files, bad option values and duplicate names."""
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:  # -sig: a spreadsheet's byte-order mark
            text = f.read()
    except OSError as e:
        raise ManifestError(f"{path}: cannot read the manifest ({e.strerror})") from None
    except UnicodeDecodeError:
        raise ManifestError(f"{path}: the manifest is not UTF-8 text") from None
    reader = csv.DictReader(text.splitlines())
    columns = reader.fieldnames or []
    unknown = [c for c in columns if c not in (*PATH_COLUMNS, "name", *SCHEMA)]
    if unknown:
        raise ManifestError(f"{path}:1: unknown column '{unknown[0]}' (columns: {', '.join(PATH_COLUMNS)}, name, "
                            f"and refine options: {', '.join(SCHEMA)})")
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise ManifestError(f"{path}:1: the header has no '{missing[0]}' column")
    base = path.parent.resolve()
    rows, names = [], {}
    for record in reader:
        line = reader.line_num
        where = f"{path}:{line}"
        if None in record or None in record.values():
            raise ManifestError(f"{where}: {len(columns)} cells expected")
        row = Row(line=line, name="", mesh="", labels="", options=dict(base_options or {}))
        for column in REQUIRED_COLUMNS:
            if not record[column].strip():
                raise ManifestError(f"{where}: the '{column}' cell is empty")
        row.mesh, row.labels = (str(base / record[c].strip()) for c in REQUIRED_COLUMNS)
        row.truth = [str(base / t.strip()) for t in record.get("truth", "").split(";") if t.strip()]
        for column in columns:
            if column in SCHEMA and record[column].strip():
                try:
                    row.options[column] = parse_option(column, record[column])
                except ValueError as e:
                    raise ManifestError(f"{where}: {e}") from None
        row.name = _check_name(record.get("name", "").strip() or Path(row.mesh).stem, where)
        if row.name in names:
            raise ManifestError(f"{where}: the name '{row.name}' is taken by line {names[row.name]}; give the "
                                f"rows a 'name' column")
        names[row.name] = line
        try:
            row.inputs = input_fingerprint(row)
        except OSError as e:
            raise ManifestError(f"{where}: {e.filename}: {e.strerror}") from None
        rows.append(row)
    if not rows:
        raise ManifestError(f"{path}: the manifest has no rows")
    return rows


def psb_manifest(folder, segmentation, out):
    """Writes a manifest for a Princeton-Segmentation-Benchmark-style folder: one row per `off/<id>.off` that has
    `seg/<segmentation>/<id>.seg`, its references `seg/Benchmark/<id>/<id>_<k>.seg` as truth. Returns the row count."""
    folder, out = Path(folder), Path(out)
    seg = folder / "seg" / segmentation
    if not seg.is_dir():
        found = sorted(p.name for p in (folder / "seg").glob("*") if p.is_dir() and p.name != "Benchmark")
        raise ManifestError(f"{seg}: no such segmentation folder (found: {', '.join(found) or 'none'})")
    meshes = sorted((folder / "off").glob("*.off"), key=lambda p: (len(p.stem), p.stem))
    rel = lambda p: os.path.relpath(p, out.parent.resolve())  # noqa: E731
    rows = []
    for mesh in meshes:
        labels = seg / f"{mesh.stem}.seg"
        if labels.is_file():
            truth = sorted((folder / "seg" / "Benchmark" / mesh.stem).glob(f"{mesh.stem}_*.seg"),
                           key=lambda p: int(p.stem.rsplit("_", 1)[1]))
            rows.append([rel(mesh.resolve()), rel(labels.resolve()), ";".join(rel(t.resolve()) for t in truth)])
    if not rows:
        raise ManifestError(f"{folder}: no off/<id>.off with a seg/{segmentation}/<id>.seg")
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(PATH_COLUMNS)
        writer.writerows(rows)
    return len(rows)
