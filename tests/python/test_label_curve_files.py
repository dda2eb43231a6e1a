"""The module's .seg reader and its label and curve writers (the formats of the command line's files)."""
import numpy as np
import pytest

import _segrefine


def test_labels_round_trip(tmp_path):
    labels = np.array([0, 3, -1, 2], np.int32)
    _segrefine.write_labels(tmp_path / "a.seg", labels)
    assert (tmp_path / "a.seg").read_text() == "0\n3\n-1\n2\n"
    assert _segrefine.read_labels(tmp_path / "a.seg", 4).tolist() == labels.tolist()


@pytest.mark.parametrize("text, faces, reason", [
    ("0\n1\n", 3, ":3: file ends after 2 labels, the mesh has 3 faces"),
    ("0\nx\n", 2, ":2: 'x' is not an integer label"),
    ("0\n-2\n", 2, ":2: label -2 is negative"),
])
def test_bad_label_files_name_the_line(tmp_path, text, faces, reason):
    (tmp_path / "b.seg").write_text(text)
    with pytest.raises(ValueError, match="^" + str(tmp_path / "b.seg") + reason):
        _segrefine.read_labels(tmp_path / "b.seg", faces)


def test_curves_as_obj_polylines(tmp_path):
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    curves = [{"points": square, "closed": True}, {"points": square[:2] + 2, "closed": False}]
    _segrefine.write_curves_obj(tmp_path / "c.obj", curves)
    lines = (tmp_path / "c.obj").read_text().splitlines()
    assert [line for line in lines if line.startswith("l")] == ["l 1 2 3 4 1", "l 5 6"]
    assert np.allclose([[float(x) for x in line.split()[1:]] for line in lines if line.startswith("v")],
                       np.vstack([square, square[:2] + 2]))
