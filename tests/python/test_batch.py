"""segrefine.batch on a LocalCluster: outputs, failure isolation, the summary, resumption, manifest errors and the
PSB manifest helper. The dataset is generated here; nothing depends on ../shared."""
import csv
import json
import os

import pytest

import _segrefine
from batch_fixtures import read_summary, run_batch, write_dataset

ROWS, BROKEN = 8, 5


def outputs(out):
    return {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.name != "summary.csv"}


def test_batch_writes_good_rows_fails_the_broken_one_and_resumes(tmp_path):
    data, out = tmp_path / "data", tmp_path / "out"
    manifest = write_dataset(data, ROWS, broken=BROKEN)
    first = run_batch(manifest, "--out", out, "--workers", 2)
    assert first.returncode == 1, first.stderr  # a row failed; the batch went on
    summary = read_summary(out)
    assert [r["name"] for r in summary] == [f"blob{i}" for i in range(ROWS)]
    assert [r["line"] for r in summary] == [str(i + 2) for i in range(ROWS)]
    broken = summary[BROKEN]
    assert broken["status"] == "failed" and broken["reason"].startswith(f"{data / 'blob5.off'}:")
    assert f"failed: blob{BROKEN} (manifest line {BROKEN + 2}): {broken['reason']}" in first.stdout
    assert not (out / f"blob{BROKEN}.seg").exists() and not (out / f"blob{BROKEN}.report.json").exists()
    assert json.loads((out / f"blob{BROKEN}.failed.json").read_text())["failed"] == broken["reason"]

    for i, row in enumerate(summary):
        if i == BROKEN:
            continue
        assert row["status"] == "done" and row["resumed"] == "0"
        V, F = _segrefine.read_mesh(data / f"blob{i}.off")
        initial = _segrefine.read_labels(data / f"blob{i}.seg", len(F))
        refined = _segrefine.read_labels(out / f"blob{i}.seg", len(F))
        assert set(refined) <= set(initial)
        report = json.loads((out / f"blob{i}.report.json").read_text())
        assert report["batch"]["inputs"]["mesh"] == str(data / f"blob{i}.off")
        assert int(row["steps"]) == report["steps"] and int(row["curves"]) == report["curve_count"]
        curves = (out / f"blob{i}.curves.obj").read_text().splitlines()
        assert sum(line.startswith("l ") for line in curves) == report["curve_count"] > 0
        # The summary's scores are the metrics of the written labels against the reference.
        truth = _segrefine.read_labels(data / f"blob{i}_truth.seg", len(F))
        for name, value in _segrefine.evaluate_segmentation(V, F, refined, truth).items():
            if name != "CD_defined":
                assert float(row[name]) == pytest.approx(value, rel=1e-9)
    assert not list(out.glob("*.tmp-*"))
    table = {line.split()[0]: line.split()[1:3] for line in first.stdout.splitlines() if line.strip()}
    assert table["done"] == [str(ROWS - 1), "0"] and table["failed"] == ["1", "0"]
    assert f"{ROWS} of {ROWS} rows run" in first.stdout

    written = outputs(out)
    second = run_batch(manifest, "--out", out, "--workers", 2)
    assert second.returncode == 1
    assert f"0 of {ROWS} rows run" in second.stdout
    again = read_summary(out)
    assert [r["status"] for r in again] == [r["status"] for r in summary]
    assert all(r["resumed"] == "1" for r in again)
    assert again[BROKEN]["reason"] == broken["reason"]
    assert outputs(out) == written  # nothing rewritten

    # A changed input (here the mesh file's time) makes its row run again, and only that row.
    os.utime(data / "blob2.off", ns=(written["blob2.seg"] + 10**9,) * 2)
    third = run_batch(manifest, "--out", out, "--workers", 1)
    assert f"1 of {ROWS} rows run" in third.stdout
    assert [r["resumed"] for r in read_summary(out)] == ["0" if i == 2 else "1" for i in range(ROWS)]


def test_option_columns_override_flags(tmp_path):
    data, out = tmp_path / "data", tmp_path / "out"
    manifest = write_dataset(data, 2)
    with open(manifest, newline="") as f:
        rows = list(csv.reader(f))
    rows[0].append("max_steps")
    rows[1].append("0")
    rows[2].append("")
    manifest.write_text("\n".join(",".join(r) for r in rows) + "\n")
    result = run_batch(manifest, "--out", out, "--workers", 1, "--max-steps", 40, "--keep-segments")
    assert result.returncode == 0, result.stdout + result.stderr
    first, second = (json.loads((out / f"blob{i}.report.json").read_text()) for i in range(2))
    assert first["steps"] == 0 and first["batch"]["inputs"]["options"] == {"max_steps": 0, "keep_segments": True}
    assert 0 < second["steps"] <= 40 and second["batch"]["inputs"]["options"]["max_steps"] == 40


@pytest.mark.parametrize("header, cells, message", [
    ("mesh,labels,colour", "blob0.off,blob0.seg,1", ":1: unknown column 'colour'"),
    ("mesh", "blob0.off", ":1: the header has no 'labels' column"),
    ("mesh,labels,max_steps", "blob0.off,blob0.seg,many", ":2: max_steps must be an integer, got 'many'"),
    ("mesh,labels,keep_segments", "blob0.off,blob0.seg,maybe", ":2: keep_segments must be true or false"),
    ("mesh,labels,scheme", "blob0.off,blob0.seg,sideways", ":2: scheme must be one of semi_implicit, explicit, got"),
    ("mesh,labels", "missing.off,blob0.seg", ":2: "),
    ("mesh,labels", "blob0.off,blob0.seg\nblob0.off,blob0.seg", ":3: the name 'blob0' is taken by line 2"),
    ("mesh,labels,name", "blob0.off,blob0.seg,../up", ":2: '../up' is not a plain file name"),
])
def test_bad_manifests_are_refused_naming_the_line(tmp_path, header, cells, message):
    write_dataset(tmp_path, 1)
    manifest = tmp_path / "bad.csv"
    manifest.write_text(f"{header}\n{cells}\n")
    result = run_batch(manifest, "--out", tmp_path / "out")
    assert result.returncode == 2
    assert result.stderr.startswith(f"segrefine.batch: {manifest}{message}"), result.stderr
    assert not (tmp_path / "out" / "summary.csv").exists()


def test_manifest_encodings(tmp_path):
    write_dataset(tmp_path, 1)
    excel, binary = tmp_path / "excel.csv", tmp_path / "binary.csv"
    # A spreadsheet's byte-order mark and CRLF lines: the header is read (the error is the row's bad cell).
    excel.write_bytes(b"\xef\xbb\xbfmesh,labels,max_steps\r\nblob0.off,blob0.seg,x\r\n")
    result = run_batch(excel, "--out", tmp_path / "out")
    assert result.returncode == 2
    assert result.stderr == f"segrefine.batch: {excel}:2: max_steps must be an integer, got 'x'\n"
    binary.write_bytes(b"mesh,labels\n\xff\xfe\n")
    result = run_batch(binary, "--out", tmp_path / "out")
    assert result.returncode == 2 and result.stderr == f"segrefine.batch: {binary}: the manifest is not UTF-8 text\n"


def test_bad_flag_values_are_refused():
    result = run_batch("m.csv", "--out", "o", "--band-rings", "wide")
    assert result.returncode == 2 and "band_rings must be an integer, got 'wide'" in result.stderr


def test_psb_manifest(tmp_path):
    psb = tmp_path / "psb"
    (psb / "off").mkdir(parents=True)
    for model in (1, 12, 2):
        (psb / "off" / f"{model}.off").write_text("OFF\n")
        (psb / "seg" / "Benchmark" / str(model)).mkdir(parents=True)
        for k in (0, 1, 10):
            (psb / "seg" / "Benchmark" / str(model) / f"{model}_{k}.seg").write_text("0\n")
    (psb / "seg" / "SDF").mkdir()
    for model in (1, 12):  # model 2 has no segmentation to refine
        (psb / "seg" / "SDF" / f"{model}.seg").write_text("0\n")
    manifest = tmp_path / "lists" / "psb.csv"
    result = run_batch("psb-manifest", psb, "--segmentation", "SDF", "--out", manifest)
    assert result.returncode == 0, result.stderr
    with open(manifest, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["mesh"] for r in rows] == ["../psb/off/1.off", "../psb/off/12.off"]
    assert rows[1]["labels"] == "../psb/seg/SDF/12.seg"
    assert rows[1]["truth"] == ";".join(f"../psb/seg/Benchmark/12/12_{k}.seg" for k in (0, 1, 10))

    missing = run_batch("psb-manifest", psb, "--segmentation", "VSA", "--out", manifest)
    assert missing.returncode == 2 and "no such segmentation folder (found: SDF)" in missing.stderr
