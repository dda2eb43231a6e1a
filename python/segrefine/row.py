"""One manifest row on a Dask worker: read, refine, score, write. Runs in the worker's process, so it imports the
native module there."""
import os
import socket
import time

import _segrefine

from .outputs import RowFiles, read_record, write_atomically, write_json


def mean_scores(V, F, labels, references):
    """Princeton metrics of `labels` averaged over the references; CD over those where it is defined (None when
    it is defined for none)."""
    scores = [_segrefine.evaluate_segmentation(V, F, labels, truth) for truth in references]
    names = [k for k in scores[0] if k != "CD_defined"]
    mean = {}
    for name in names:
        values = [s[name] for s in scores if name != "CD" or s["CD_defined"]]
        mean[name] = sum(values) / len(values) if values else None
    return mean


def _reason(error):
    return str(error) or type(error).__name__


def refine_row(row, out_dir):
    """Returns the row's report (written to DIR/<name>.report.json), or {"failed": reason} when its inputs or the
    core fail. A report already there from the same inputs is returned as it is, so a retried or resumed row is
    not refined twice. Errors writing the outputs propagate: Dask retries the row."""
    files = RowFiles(out_dir, row.name)
    done = read_record(files.report, row.inputs)
    if done is not None:
        return done
    start = time.perf_counter()
    # The row's own failures (bad input, core errors) make a failed row; the batch goes on.
    try:
        V, F = _segrefine.read_mesh(row.mesh)
        labels = _segrefine.read_labels(row.labels, len(F))
        references = [_segrefine.read_labels(path, len(F)) for path in row.truth]
    except Exception as e:
        return {"failed": _reason(e)}
    try:
        out = _segrefine.refine(V, F, labels, **row.options)
    except Exception as e:
        return {"failed": f"{row.mesh}: refine: {_reason(e)}"}
    try:
        scores = mean_scores(V, F, out["face_labels"], references) if references else {}
    except Exception as e:
        return {"failed": f"{row.mesh}: scores: {_reason(e)}"}
    write_atomically(files.labels, lambda path: _segrefine.write_labels(path, out["face_labels"]))
    write_atomically(files.curves, lambda path: _segrefine.write_curves_obj(path, out["curves"]))
    report = out["report"]
    report["batch"] = {"inputs": row.inputs, "seconds": time.perf_counter() - start, "scores": scores,
                       "references": len(references), "worker": f"{socket.gethostname()}:{os.getpid()}"}
    write_json(files.report, report)
    return report
