"""Princeton metrics against the benchmark's original evaluation program (../shared/data/psb/reference).

The reference values are printed with 6 decimals, and with 6 significant digits above 1 (so 1.15469 appears as
1.154690): every metric agrees to within half a unit of that last printed digit, plus 10 % for float noise.
Skipped when the shared data is absent (set SEGREFINE_SHARED, or place `shared` next to the repository).
"""
import csv
import math
import os
from pathlib import Path

import numpy as np
import pytest

import _segrefine

REPO = Path(__file__).resolve().parents[2]
SHARED = Path(os.environ.get("SEGREFINE_SHARED", REPO.parent / "shared"))
PSB = SHARED / "data" / "psb"
pytestmark = pytest.mark.skipif(
    not (PSB / "reference").is_dir(),
    reason=f"the Princeton benchmark's reference values are not shipped with the repository (none under {PSB}); "
           "set SEGREFINE_SHARED to a copy of the shared data to check the metrics against them")

METRICS = ["CD", "GCEf", "LCEf", "GCEa", "LCEa", "HD", "Rm", "Rf", "RI"]
# Every HUMAN_STRIDE-th row of the 2567 human pairs keeps the run short; the CGAL files are checked in full.
HUMAN_STRIDE = 4


def tolerance(reference):
    last_digit = max(1e-6, 10.0 ** (math.floor(math.log10(abs(reference))) - 5)) if reference else 1e-6
    return 0.55 * last_digit


_meshes, _labels = {}, {}


def mesh(model):
    if model not in _meshes:
        _meshes[model] = _segrefine.read_mesh(str(PSB / "off" / f"{model}.off"))
    return _meshes[model]


def labels(path):
    if path not in _labels:
        _labels[path] = np.array(path.read_text().split(), dtype=np.int64)
    return _labels[path]


def rows(name, stride=1):
    with open(PSB / "reference" / name, newline="") as f:
        return list(csv.DictReader(f, delimiter="\t"))[::stride]


def check(cases):
    """cases: (model, labels path, truth path, reference row)."""
    failures = []
    for model, a_path, b_path, row in cases:
        V, F = mesh(model)
        got = _segrefine.evaluate_segmentation(V, F, labels(a_path), labels(b_path))
        for key in METRICS:
            reference = float(row[key])
            if math.isnan(reference):  # CD with a single-segment input: no cut
                if key != "CD" or got["CD_defined"] or not math.isnan(got["CD"]):
                    failures.append(f"{a_path.name} vs {b_path.name} {key}: {got[key]} where the reference is nan")
            elif abs(got[key] - reference) > tolerance(reference):
                failures.append(f"{a_path.name} vs {b_path.name} {key}: {got[key]:.7f}, reference {row[key]}")
    assert not failures, f"{len(failures)} disagreements, first: " + "; ".join(failures[:5])


def test_human_pairs_agree_with_the_original_program():
    cases = []
    for row in rows("human_subset38_pairs.tsv", HUMAN_STRIDE):
        model, (i, j) = row["model"], row["pair"].split("-")
        folder = PSB / "seg" / "Benchmark" / model
        cases.append((model, folder / f"{model}_{i}.seg", folder / f"{model}_{j}.seg", row))
    assert len(cases) > 600
    check(cases)


@pytest.mark.parametrize("method", ["CGAL_SDF_k5_l0.26", "CGAL_SDF_k5_l0.08"])
def test_cgal_segmentations_agree_with_the_original_program(method):
    cases = []
    for row in rows(f"{method}_subset38_per_ref.tsv"):
        model = row["model"]
        truth = PSB / "seg" / "Benchmark" / model / f"{model}_{row['ref']}.seg"
        cases.append((model, PSB / "seg" / method / f"{model}.seg", truth, row))
    assert len(cases) == 450
    check(cases)


@pytest.mark.parametrize("model", ["341", "342"])
def test_sdf_segmentation_reproduces_the_benchmark_files(model):
    # The files were made with CGAL 5.5.1 defaults (5 clusters, smoothing 0.26); with that CGAL the labels are
    # identical. Other CGAL versions may move a few faces, so the test asks for near-identity.
    V, F = mesh(model)
    expected = labels(PSB / "seg" / "CGAL_SDF_k5_l0.26" / f"{model}.seg")
    got = _segrefine.segment_sdf(V, F, clusters=5, smoothing=0.26)
    scores = _segrefine.evaluate_segmentation(V, F, got, expected)
    assert scores["HD"] < 0.01 and scores["RI"] < 0.01, scores
