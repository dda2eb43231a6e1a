"""Bad input through the Python API and the `segrefine` command line: every case is refused with ValueError (Python)
or exit code 2 and one line on stderr (CLI), and the message names the problem; nothing crashes, hangs or allocates
what a header claims. The files are written here, in a temporary directory. Valid but awkward files read correctly."""
import os
import struct
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import _segrefine
import meshes

REPO = Path(__file__).resolve().parents[2]
EXE = Path(os.environ.get("SEGREFINE_BUILD", REPO / "build")) / "segrefine"

TRIANGLE_VERTICES = "0 0 0\n1 0 0\n0 1 0\n"
PLY_HEADER = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n")


def run(*args):
    return subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True, timeout=120)


def assert_cli_refuses(result, *fragments):
    """Exit code 2, nothing on stdout, one line on stderr holding every fragment."""
    assert result.returncode == 2, result
    assert result.stdout == ""
    message = result.stderr.rstrip("\n")
    assert "\n" not in message, message
    for fragment in fragments:
        assert fragment in message, message


def binary_ply(vertices, faces, count_type="B", header_count=None, little=True):
    """A binary PLY with float x y z and a list of int vertex_indices whose length has struct type count_type."""
    order = "<" if little else ">"
    names = {"B": "uchar", "I": "uint", "i": "int"}
    header = (f"ply\nformat binary_{'little' if little else 'big'}_endian 1.0\nelement vertex {len(vertices)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              f"element face {len(faces)}\nproperty list {names[count_type]} int vertex_indices\nend_header\n")
    body = b"".join(struct.pack(order + "3f", *v) for v in vertices)
    for face in faces:
        count = len(face) if header_count is None else header_count
        body += struct.pack(order + count_type, count) + struct.pack(order + f"{len(face)}i", *face)
    return header.encode() + body


def write_off(path, V, F):
    path.write_text(f"OFF\n{len(V)} {len(F)} 0\n" + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V) +
                    "".join(f"3 {a} {b} {c}\n" for a, b, c in F))


def tetrahedron():
    """Closed, outward, four distinct faces: CGAL's SDF gives it four distinct values."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)
    return V, F


# (file name, content, fragment of the reason). Each file goes through _segrefine.read_mesh and `segrefine segment`.
BAD_FILES = [
    # OFF
    ("words.off", "this is not a mesh\n", "not an OFF file: it starts with 'this'"),
    ("binary.off", "OFF BINARY\n" + "\0" * 16, "binary OFF is not supported"),
    ("glued_comment.off", "OFF# 0 1 0 -2 3\n0 0 0\n",  # CGAL would take 0 1 0 for the counts
     ":1: 'OFF' is followed by '#' with no space"),
    ("no_counts.off", "OFF\n3\n", "the OFF counts line must hold 'vertices faces [edges]'"),
    ("negative_count.off", "OFF\n-3 1 0\n", "OFF count '-3' is not a non-negative integer"),
    ("huge_vertex_count.off", "OFF\n3000000000 1 0\n0 0 0\n",
     "the header's 3000000000 vertices and 1 faces cannot fit in the 6 bytes"),
    ("huge_face_count.off", "OFF\n3 100000000 0\n" + TRIANGLE_VERTICES + "3 0 1 2\n", "100000000 faces cannot fit"),
    ("two_to_31_corners.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "2147483648 0 1 2\n",
     "face 0 claims 2147483648 corners but its line lists 3"),
    ("two_corners.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "2 0 1\n", ":6: face 0 has 2 corners (at least 3)"),
    ("fractional_index.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "3 0 1.5 2\n",
     ":6: face 0: corner '1.5' is not a vertex index"),
    ("index_out_of_range.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "3 0 1 7\n",
     "face 0 refers to vertex 7 but the file has 3 vertices"),
    ("negative_index.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "3 0 -1 2\n", "face 0 refers to vertex -1"),
    ("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
     ":4: vertex 1: coordinate 'nan' is not a finite number"),
    ("overflow.off", "OFF\n3 1 0\n0 0 0\n1e400 0 0\n0 1 0\n3 0 1 2\n", "coordinate '1e400' is not a finite number"),
    ("short_vertex.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "vertex 1 has 2 coordinates (3 expected)"),
    ("more_faces.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "3 0 1 2\n3 0 2 1\n",
     ":7: the file goes on after the header's 3 vertices and 1 faces"),
    ("few_vertices.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n# a comment long enough for three vertices\n",
     "file ends after 2 of the header's 3 vertices"),
    ("few_faces.off", "OFF\n3 2 0\n" + TRIANGLE_VERTICES + "3 0 1 2\n", "file ends after 1 of the header's 2 faces"),
    ("word_count.off", "OFF\n3 1 0\n" + TRIANGLE_VERTICES + "x 0 1 2\n", "face 0: corner count 'x' is not an integer"),
    ("dimension.off", "nOFF\n4\n3 1 0\n", "OFF dimension '4' (only 3 is supported)"),
    ("homogeneous.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n3 0 1 2\n",
     "vertex 1 has the homogeneous coordinate 0"),
    # OBJ
    ("fractional_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2.5 3\n",
     ":4: face 0: corner '2.5' is not a vertex index"),
    ("zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "face 0: vertex id 0 (OBJ counts from 1)"),
    ("index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "face 0 refers to vertex 9 but the file has 3"),
    ("relative_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n", "relative vertex id -4 goes before the first"),
    ("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 1: coordinate 'nan' is not a finite number"),
    ("short_vertex.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", "vertex 1 has 2 coordinates (3 expected)"),
    ("two_corners.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "face 0 has 2 corners (at least 3)"),
    ("polyline.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n", "unknown OBJ statement 'l'"),
    ("word_corner.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "face 0: corner 'x' is not a vertex index"),
    ("tabs.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1\t2\t3\n", "OBJ corners separated by tabs?"),
    # PLY
    ("property_first.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 3\nend_header\n",
     ":3: property before any element"),
    ("no_magic.ply", "PLY file\nformat ascii 1.0\n", ":1: not a PLY file"),
    ("format.ply", "ply\nformat utf8 1.0\nend_header\n", ":2: unknown PLY format 'utf8'"),
    ("no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "the PLY header has no end_header line"),
    ("type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty real x\nend_header\n", "unknown PLY type 'real'"),
    ("list_count_type.ply", PLY_HEADER.replace("list uchar int", "list float int") + TRIANGLE_VERTICES + "3 0 1 2\n",
     "list count type 'float' is not a PLY integer type"),
    ("huge_vertex_count.ply", PLY_HEADER.replace("vertex 3", "vertex 4000000000") + TRIANGLE_VERTICES + "3 0 1 2\n",
     "the PLY header's 4000000000 vertex elements cannot fit"),
    ("huge_list.ply", PLY_HEADER.replace("uchar", "uint") + TRIANGLE_VERTICES + "2147483648 0 1 2\n",
     "a list of 2147483648 values cannot fit in the rest of the file"),
    ("huge_list_binary.ply", binary_ply([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], "I", 2 ** 31),
     "a list of 2147483648 values cannot fit"),
    ("fractional_index.ply", PLY_HEADER + TRIANGLE_VERTICES + "3 0 1.5 2\n",
     ":13: face 0, property vertex_indices: '1.5' is not an integer"),
    ("index_out_of_range.ply", PLY_HEADER + TRIANGLE_VERTICES + "3 0 1 5\n",
     "face 0 refers to vertex 5 but the file has 3"),
    ("nan.ply", PLY_HEADER + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
     ":11: vertex 1, property x: 'nan' is not a finite number"),
    ("nan_binary.ply", binary_ply([(0, 0, 0), (float("nan"), 0, 0), (0, 1, 0)], [(0, 1, 2)]),
     "vertex 1, property x is not a finite number"),
    ("no_faces.ply", PLY_HEADER.split("element face")[0] + "end_header\n" + TRIANGLE_VERTICES,
     "the PLY header has no face element"),
    ("short_indices.ply", PLY_HEADER.replace("uchar int", "uchar short") + TRIANGLE_VERTICES + "3 0 1 2\n",
     "holds short (CGAL's reader takes int or uint)"),
    ("trailing_data.ply", PLY_HEADER + TRIANGLE_VERTICES + "3 0 1 2\n3 0 2 1\n", "data after the last element"),
    ("missing_z.ply", PLY_HEADER.replace("property float z\n", "") + "0 0\n1 0\n0 1\n3 0 1 2\n",
     "the PLY vertex element has no property z"),
    ("empty_element.ply", PLY_HEADER.replace("end_header", "element junk 1000000\nend_header") + TRIANGLE_VERTICES +
     "3 0 1 2\n", "the PLY element junk has 1000000 entries but no properties"),
    ("truncated.ply", PLY_HEADER + "0 0 0\n1 0 0\n0 1\n" + " " * 20 + "\n", "file ends in vertex 2, property z"),
    ("two_corners.ply", PLY_HEADER + TRIANGLE_VERTICES + "2 0 1\n", "face 0 has 2 corners (at least 3)"),
    # What CGAL prints when it refuses a file joins the one-line reason.
    ("face_without_indices.ply", PLY_HEADER.replace("element face 1\n", "element face 1\nproperty uchar flag\n"
                                                    "element faces 1\n") + TRIANGLE_VERTICES + "1\n3 0 1 2\n",
     "not a readable .ply file (CGAL: Error: can't find vertex indices in PLY input)"),
]


@pytest.fixture
def bad_file(tmp_path, request):
    name, content, fragment = request.param
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path, fragment


@pytest.mark.parametrize("bad_file", BAD_FILES, ids=[case[0] for case in BAD_FILES], indirect=True)
def test_read_mesh_refuses(bad_file):
    path, fragment = bad_file
    with pytest.raises(ValueError) as error:
        _segrefine.read_mesh(path)
    assert str(error.value).startswith(str(path) + ":"), error.value
    assert fragment in str(error.value)


@pytest.mark.parametrize("bad_file", BAD_FILES, ids=[case[0] for case in BAD_FILES], indirect=True)
def test_cli_refuses(bad_file, tmp_path):
    path, fragment = bad_file
    assert_cli_refuses(run("segment", path, "--out", tmp_path / "out.seg"), f"segrefine segment: {path}:", fragment)
    assert not (tmp_path / "out.seg").exists()


def test_valid_but_awkward_files_read_the_same_mesh(tmp_path):
    """Comments, colours, texture and normal ids, extra PLY properties, binary PLY of either byte order and CRLF line
    ends pass the checks and give the same triangles."""
    corners = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    files = {
        "plain.off": "OFF\n4 1 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in corners) + "4 0 1 2 3\n",
        "comments.off": "# made by hand\nOFF # keyword\n4 1 0\n" + "".join(f"{x} {y} {z} # v\n" for x, y, z in corners)
                        + "\n4 0 1 2 3 255 0 0\n# end\n",
        "colours.off": "COFF\n4 1 0\n" + "".join(f"{x} {y} {z} 255 0 0 255\n" for x, y, z in corners) + "4 0 1 2 3\n",
        "crlf.off": ("OFF\n4 1 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in corners) +
                     "4 0 1 2 3\n").replace("\n", "\r\n"),
        "slashes.obj": "".join(f"v {x} {y} {z}\n" for x, y, z in corners) +
                       "vt 0 0\nvn 0 0 1\ng quad\nf 1/1/1 2/1/1 -2//1 -1\n",
        "extra.ply": ("ply\nformat ascii 1.0\ncomment hand\nelement vertex 4\nproperty double x\nproperty double y\n"
                      "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                      "element face 1\nproperty list uchar uint vertex_indices\nproperty float quality\nend_header\n" +
                      "".join(f"{x} {y} {z} 10 20 30\n" for x, y, z in corners) + "4 0 1 2 3 0.5\n"),
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text, newline="")
    (tmp_path / "little.ply").write_bytes(binary_ply(corners, [(0, 1, 2, 3)]))
    (tmp_path / "big.ply").write_bytes(binary_ply(corners, [(0, 1, 2, 3)], little=False))
    for name in list(files) + ["little.ply", "big.ply"]:
        V, F = _segrefine.read_mesh(tmp_path / name)
        np.testing.assert_array_equal(V, np.array(corners, dtype=np.float64), err_msg=name)
        np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3]], err_msg=name)


def test_read_mesh_arguments():
    with pytest.raises(ValueError, match="path must be a str or os.PathLike, got int"):
        _segrefine.read_mesh(3)
    with pytest.raises(ValueError, match="path must be a str or os.PathLike, got bytes"):
        _segrefine.read_mesh(b"mesh.off")
    with pytest.raises(ValueError, match=r"read_mesh\(\) has no option 'format' \(its options: path\)"):
        _segrefine.read_mesh("mesh.off", format="off")


# --- segment: validated before CGAL runs ---


def open_box():
    """An icosphere with its first face removed: closed but for one triangular hole."""
    V, F = meshes.icosphere(1)
    return V, F[1:]


def assert_segment_refuses(tmp_path, V, F, fragment, clusters=5):
    """Through both entry points: segment_sdf raises ValueError and `segrefine segment` exits with 2, both naming
    the problem (the CLI after the file's path)."""
    with pytest.raises(ValueError) as error:
        _segrefine.segment_sdf(V, F, clusters=clusters)
    assert fragment in str(error.value)
    path = tmp_path / "mesh.off"
    write_off(path, V, F)
    assert_cli_refuses(run("segment", path, "--segments", clusters, "--out", tmp_path / "o.seg"), f"{path}: {fragment}")


@pytest.mark.parametrize("clusters", [1, 5])
def test_segment_refuses_an_open_mesh(tmp_path, clusters):
    V, F = open_box()
    assert_segment_refuses(tmp_path, V, F, "the mesh is open: edge (", clusters)
    with pytest.raises(ValueError, match=r"the mesh is open: edge \(\d+, \d+\) of face \d+ has no face on its other "
                                         r"side \(the shape diameter function needs a closed mesh: fill its holes"):
        _segrefine.segment_sdf(V, F, clusters=clusters)


def test_segment_refuses_non_finite_coordinates():
    V, F = tetrahedron()
    for value in [np.nan, np.inf, -np.inf]:
        V[2, 1] = value
        with pytest.raises(ValueError, match="vertex 2 has a non-finite coordinate"):
            _segrefine.segment_sdf(V, F)


def test_segment_refuses_a_zero_area_face(tmp_path):
    V, F = tetrahedron()
    V[3] = V[1]  # faces 1 and 3 keep three distinct ids but lose their area
    assert_segment_refuses(tmp_path, V, F, "face 1 has zero area")


def test_segment_refuses_bad_orientation(tmp_path):
    V, F = tetrahedron()
    F[2] = F[2, ::-1]
    assert_segment_refuses(tmp_path, V, F, "face 2 cannot join the mesh")


def test_segment_refuses_indices_out_of_range():
    V, F = tetrahedron()
    F[1, 2] = 7
    with pytest.raises(ValueError, match=r"face 1 refers to vertex 7 \(the mesh has 4\)"):
        _segrefine.segment_sdf(V, F)


@pytest.mark.parametrize("clusters", [0, -3, 51, 10 ** 6])
def test_segment_cluster_count_range(clusters):
    V, F = tetrahedron()
    with pytest.raises(ValueError, match=rf"clusters must lie in \[1, 50\], got {clusters}"):
        _segrefine.segment_sdf(V, F, clusters=clusters)


def test_cli_segment_cluster_count_range(tmp_path):
    V, F = tetrahedron()
    path = tmp_path / "tet.off"
    write_off(path, V, F)
    assert_cli_refuses(run("segment", path, "--segments", 100000, "--out", tmp_path / "o.seg"),
                       "--segments: must lie in [1, 50], got 100000")


def test_segment_smoothing_nan():
    V, F = tetrahedron()
    with pytest.raises(ValueError, match=r"smoothing must lie in \[0, 1\], got nan"):
        _segrefine.segment_sdf(V, F, smoothing=float("nan"))


def test_segment_uses_at_most_the_distinct_sdf_values(tmp_path):
    """CGAL's k-means loops forever with more clusters than distinct values (a tetrahedron has four): the count used
    is clamped, and said by a warning and on the CLI's stdout."""
    V, F = tetrahedron()
    with pytest.warns(UserWarning, match="segment_sdf: 4 clusters, not 5: the mesh has only 4 distinct SDF values"):
        labels = _segrefine.segment_sdf(V, F, clusters=5)
    assert labels.shape == (4,) and labels.min() == 0
    path = tmp_path / "tet.off"
    write_off(path, V, F)
    result = run("segment", path, "--segments", 50, "--out", tmp_path / "o.seg")
    assert result.returncode == 0, result.stderr
    assert "(4 clusters, not 50: the mesh has only 4 distinct SDF values)" in result.stdout
    assert len((tmp_path / "o.seg").read_text().split()) == 4
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _segrefine.segment_sdf(V, F, clusters=4)  # as many clusters as values: no warning


@pytest.mark.parametrize("option, value, message", [
    ("clusters", "5", "clusters must be an integer, got str '5'"),
    ("clusters", 2.0, "clusters must be an integer, got float 2.0"),
    ("clusters", True, "clusters must be an integer, got bool True"),
    ("clusters", 2 ** 40, "clusters = 1099511627776 is out of range"),
    ("smoothing", "0.2", "smoothing must be a number, got str '0.2'"),
    ("smoothing", None, "smoothing must be a number, got NoneType None"),
    ("clusterz", 3, r"segment_sdf\(\) has no option 'clusterz' \(its options: clusters, smoothing\)"),
])
def test_segment_option_types(option, value, message):
    V, F = tetrahedron()
    with pytest.raises(ValueError, match=message):
        _segrefine.segment_sdf(V, F, **{option: value})


def test_numpy_scalars_and_lists_are_accepted():
    V, F = tetrahedron()
    expected = _segrefine.segment_sdf(V, F, clusters=2)
    np.testing.assert_array_equal(_segrefine.segment_sdf(V.tolist(), F.tolist(), clusters=np.int64(2),
                                                         smoothing=np.float32(0.26)), expected)


@pytest.mark.parametrize("V, F, message", [
    ("vertices", None, "V must be a numeric array, got str 'vertices'"),
    (None, None, "V must be a numeric array, got NoneType None"),
    ([[0, 0, 0], [1, 0]], None, r"V must be a numeric array, got list \[\[0, 0, 0\], \[1, 0\]\]"),
    (None, [[0, 1, 2], [0, 1]], r"F must be a numeric array, got list"),
    (None, [[0.0, 1.0, 2.0]], "F must be int32 or int64, got float64"),
])
def test_mesh_argument_types(V, F, message):
    V0, F0 = tetrahedron()
    V = V0 if V is None and "V must" not in message else V
    F = F0 if F is None else F
    with pytest.raises(ValueError, match=message):
        _segrefine.segment_sdf(V, F)


def test_evaluate_segmentation_arguments():
    V, F = tetrahedron()
    labels = np.zeros(4, dtype=np.int32)
    with pytest.raises(ValueError, match="labels must be an integer array, got float64"):
        _segrefine.evaluate_segmentation(V, F, [0.5, 0, 0, 0], labels)
    with pytest.raises(ValueError, match="truth must be a numeric array, got str 'abcd'"):
        _segrefine.evaluate_segmentation(V, F, labels, "abcd")
    with pytest.raises(ValueError, match=r"evaluate_segmentation\(\) has no option 'metric'"):
        _segrefine.evaluate_segmentation(V, F, labels, labels, metric="CD")
    assert _segrefine.evaluate_segmentation(V, F, [0, 0, 1, 1], labels)["CD_defined"] is False


# --- corner colours: checked before they are averaged (the mesh is validated later) ---


def square_corner_colours():
    V, F = meshes.grid(2)
    return V, F, np.full((len(F), 3, 3), 0.5)


@pytest.mark.parametrize("bad_index, message", [(9, r"face 1 refers to vertex 9 \(the mesh has 9\)"),
                                                (-1, r"face 1 refers to vertex -1 \(the mesh has 9\)")])
def test_corner_colours_refuse_face_indices_out_of_range(bad_index, message):
    V, F, colours = square_corner_colours()
    F[1, 2] = bad_index
    with pytest.raises(ValueError, match=message):
        _segrefine.refine(V, F, np.zeros(len(F), dtype=np.int32), criterion="colour", corner_colours=colours)


def test_corner_colours_refuse_non_finite_positions():
    V, F, colours = square_corner_colours()
    V[4, 0] = np.nan
    with pytest.raises(ValueError, match="vertex 4 has a non-finite coordinate"):
        _segrefine.refine(V, F, np.zeros(len(F), dtype=np.int32), criterion="colour", corner_colours=colours)
