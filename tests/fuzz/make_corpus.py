"""Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/): small valid files of every format the
readers take, a few malformed ones, and byte strings for fuzz_refine. Run from anywhere; the output is committed."""
import struct
from pathlib import Path

OUT = Path(__file__).resolve().parent / "corpus"

TETRA_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TETRA_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def off(vertices, faces, keyword="OFF"):
    return (f"{keyword}\n# a comment\n{len(vertices)} {len(faces)} 0\n" +
            "".join(" ".join(map(str, v)) + "\n" for v in vertices) +
            "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces)).encode()


def obj(vertices, faces, style=""):
    text = "# comment\no tetra\n" + "".join("v " + " ".join(map(str, v)) + "\n" for v in vertices)
    text += "vt 0 0\nvn 0 0 1\n"
    for f in faces:
        text += "f " + " ".join(f"{i + 1}{style}" for i in f) + "\n"
    return text.encode()


def ply_ascii(vertices, faces):
    header = (f"ply\nformat ascii 1.0\ncomment made by make_corpus.py\nelement vertex {len(vertices)}\n"
              "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
              f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    return (header + "".join(" ".join(map(str, v)) + " 255\n" for v in vertices) +
            "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces)).encode()


def ply_binary(vertices, faces, little=True, count_type="B", index_type="i"):
    order = "<" if little else ">"
    names = {"B": "uchar", "I": "uint", "i": "int"}
    header = (f"ply\nformat binary_{'little' if little else 'big'}_endian 1.0\nelement vertex {len(vertices)}\n"
              "property double x\nproperty double y\nproperty double z\n"
              f"element face {len(faces)}\nproperty list {names[count_type]} {names[index_type]} vertex_indices\n"
              "end_header\n")
    body = b"".join(struct.pack(order + "3d", *v) for v in vertices)
    for f in faces:
        body += struct.pack(order + count_type, len(f)) + struct.pack(order + f"{len(f)}{index_type}", *f)
    return header.encode() + body


# The first byte picks the reader (fuzz_mesh_readers.cpp): '0' OFF, '1' OBJ, '2' PLY, '3' .seg.
MESH_READERS = {
    "off_tetra": b"0" + off(TETRA_V, TETRA_F),
    "off_quad": b"0" + off([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2, 3)]),
    "off_face_colour": b"0" + off(TETRA_V, TETRA_F).replace(b"3 0 2 1\n", b"3 0 2 1 255 0 0\n"),
    "off_extra_face": b"0" + off(TETRA_V, TETRA_F) + b"3 0 1 2\n",
    "obj_tetra": b"1" + obj(TETRA_V, TETRA_F),
    "obj_slashes": b"1" + obj(TETRA_V, TETRA_F, "/1/1"),
    "obj_normals": b"1" + obj(TETRA_V, TETRA_F, "//1"),
    "obj_negative": b"1" + b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n",
    "ply_ascii": b"2" + ply_ascii(TETRA_V, TETRA_F),
    "ply_little": b"2" + ply_binary(TETRA_V, TETRA_F),
    "ply_big_uint": b"2" + ply_binary(TETRA_V, TETRA_F, little=False, count_type="I", index_type="I"),
    "ply_property_first": b"2" + b"ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n0\n",
    "coff_rgba": b"0" + b"COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 0.5 0.5 0.5\n",
    "coff_index": b"0" + b"COFF\n3 1 0\n0 0 0 7\n1 0 0 8\n0 1 0 9\n3 0 1 2 3\n",
    "stcnoff": b"0" + b"STCNOFF\n3 1 0\n" + b"".join(b"%d %d 0 0 0 1 0.5 0.5 0.5 0 0\n" % (i % 2, i // 2)
                                                        for i in range(3)) + b"3 0 1 2\n",
    # Inputs that once crashed the readers, kept as regression seeds: an integer PLY x (a null dereference in
    # CGAL's PLY_element::assign), STOFF without colours (CGAL reads texture coordinates at an uninitialised
    # offset), an empty PLY element without properties (a division by zero in the size check), an OFF counts line
    # without the edge count (CGAL takes it from the next line and reads COFF colours past the line's values), a
    # '#' glued to the keyword (CGAL drops it and reads the comment as the counts: a corner count of -2).
    "coff_two_counts": b"0" + b"COFF 1 0\n0 0 0 7 1 2\n",
    "off_glued_comment": b"0" + b"OFF# 0 1 0  -2 3Y\n0 0 0\n",
    "ply_empty_element": b"2" + ply_ascii(TETRA_V, TETRA_F).replace(b"element vertex", b"element empty 0\nelement vertex"),
    "ply_integer_x": b"2" + ply_ascii(TETRA_V, TETRA_F).replace(b"property float x", b"property uint8 x"),
    "stoff_without_colours": b"0" + b"STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n",
    "seg_labels": b"3" + b"0\n1\n-1\n2\n",
    "seg_blank_end": b"3" + b"0\n0\n\n\n",
}


def refine_seeds():
    """fuzz_refine decodes its bytes with FuzzedDataProvider: a few fixed patterns and ramps."""
    seeds = {"zeros": bytes(64), "ones": bytes([1]) * 64, "ramp": bytes(range(256)),
             "ramp_short": bytes(range(0, 256, 7)), "high": bytes([255]) * 48}
    for k in range(6):
        seeds[f"mixed_{k}"] = bytes((37 * i * (k + 1) + 11 * k) % 256 for i in range(96))
    return seeds


def main():
    for target, seeds in (("mesh_readers", MESH_READERS), ("refine", refine_seeds())):
        directory = OUT / target
        directory.mkdir(parents=True, exist_ok=True)
        for name, data in seeds.items():
            (directory / name).write_bytes(data)


if __name__ == "__main__":
    main()
