"""The batch's summary: DIR/summary.csv (one row per manifest row) and the short table printed at the end."""
import csv
import io

from .outputs import write_atomically

COLUMNS = ["line", "name", "status", "resumed", "reason", "seconds", "cpu_seconds", "steps", "converged", "curves"]


def summary_row(row, outcome, resumed):
    """`outcome`: the row's report, or {"failed": reason}."""
    entry = {"line": row.line, "name": row.name, "resumed": int(resumed)}
    if "failed" in outcome:
        return {**entry, "status": "failed", "reason": outcome["failed"]}
    batch = outcome["batch"]
    return {**entry, "status": "done", "reason": "" if outcome["converged"] else outcome["reason"],
            "seconds": round(batch["seconds"], 3), "cpu_seconds": round(outcome["seconds"]["total"], 3),
            "steps": outcome["steps"], "converged": int(outcome["converged"]), "curves": outcome["curve_count"],
            **batch["scores"]}


def score_names(entries):
    """The metric columns, in the order the module reports them."""
    names = []
    for entry in entries:
        names += [k for k in entry if k not in COLUMNS and k not in names]
    return names


def write_summary(path, entries):
    columns = COLUMNS + score_names(entries)
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(entries)

    def write(temporary):
        with open(temporary, "w", newline="") as f:
            f.write(text.getvalue())
    write_atomically(path, write)


def _mean(values):
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else None


def table(entries, wall_seconds):
    """Rows done and failed, wall time and rate, and per status the mean seconds per row and mean scores."""
    scores = score_names(entries)
    header = ["status", "rows", "resumed", "s/row"] + scores
    lines = [header]
    for status in ("done", "failed"):
        group = [e for e in entries if e["status"] == status]
        means = [_mean([e.get(c) for e in group]) for c in ["seconds"] + scores]
        lines.append([status, str(len(group)), str(sum(e["resumed"] for e in group))] +
                     ["" if m is None else f"{m:.3f}" for m in means])
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    text = ["  ".join(cell.rjust(w) for cell, w in zip(line, widths)) for line in lines]
    ran = sum(not e["resumed"] for e in entries)
    rate = f" ({ran / wall_seconds:.2f} rows/s)" if ran and wall_seconds > 0 else ""
    return "\n".join(text + [f"{ran} of {len(entries)} rows run in {wall_seconds:.1f} s{rate}"])
