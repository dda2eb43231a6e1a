# SPDX-License-Identifier: GPL-3.0-or-later
"""pipeline.py: the add-on's logic without bpy (runs inside Blender here, and under plain pytest as well)."""
import numpy as np
import pytest


@pytest.fixture
def pipeline(addon):
    return addon.pipeline


def test_options_defaults_and_validation(pipeline):
    assert pipeline.validate_options({})["criterion"] == "concavity"
    assert pipeline.validate_options({"criterion": "COLOR"})["criterion"] == "colour"
    for bad, word in (({"criterion": "hue"}, "criterion"), ({"band_rings": 0}, "band_rings"),
                      ({"max_steps": 2.5}, "integer"), ({"gamma": -1.0}, "gamma"), ({"balloon": float("nan")},
                                                                                      "finite"),
                      ({"keep_segments": 1}, "true or false"), ({"speed": 1}, "unknown option")):
        with pytest.raises(ValueError, match=word):
            pipeline.validate_options(bad)


def test_srgb_transfer_round_trip(pipeline):
    linear = np.linspace(0, 1, 101)
    assert np.allclose(pipeline.linear_from_srgb(pipeline.srgb_from_linear(linear)), linear, atol=1e-12)
    assert pipeline.srgb_from_linear(0.214041140)[()] == pytest.approx(0.5, abs=1e-6)  # mid grey
    assert pipeline.srgb_from_linear(0.002)[()] == pytest.approx(12.92 * 0.002)


def test_sample_image_bilinear_and_repeat(pipeline):
    pixels = np.zeros((2, 4, 3))
    pixels[:, 2:, 0] = 1.0  # right half red (columns 2, 3)
    uv = np.array([[0.125, 0.25], [0.875, 0.75], [0.5, 0.5], [1.875, -0.75]])
    red = pipeline.sample_image(pixels, uv)[:, 0]
    assert red[0] == 0.0 and red[1] == 1.0 and red[2] == pytest.approx(0.5) and red[3] == 1.0


def test_labels_compaction_and_back(pipeline):
    compact, values = pipeline.compact_labels([7, -1, 3, 7, 10])
    assert compact.tolist() == [1, -1, 0, 1, 2] and values.tolist() == [3, 7, 10]
    assert pipeline.user_values(np.array([2, 0, -1, 3]), values).tolist() == [10, 3, -1, 11]


def test_polygon_labels_by_majority_area(pipeline):
    labels = pipeline.polygon_labels_from_triangles(np.array([0, 1, 1, 2]), np.array([0, 0, 1, 1]),
                                                    np.array([3.0, 1.0, 1.0, 2.0]), 3)
    assert labels.tolist() == [0, 2, -1]


def test_vertex_weights_to_region(pipeline):
    weights = np.array([1.0, 1.0, 0.0, 0.0, 1.0])
    region = pipeline.face_labels_from_vertex_weights(weights, np.array([0, 1, 4, 1, 2, 3]), np.array([0, 3]))
    assert region.tolist() == [1, 0]


def test_labels_from_colours(pipeline):
    colours = np.array([[1, 0, 0], [0.98, 0.01, 0.02], [0, 0, 1], [0.5, 0.5, 0.5]])
    labels = pipeline.labels_from_colours(colours)
    assert labels[0] == labels[1] and len(set(labels.tolist())) == 3


def test_refine_mesh_checks_and_maps_back(pipeline, fake):
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]], dtype=np.int32)
    mesh = pipeline.MeshArrays(V=V, F=F, triangle_polygons=np.array([0, 0, 1, 1], np.int32),
                               triangle_loops=np.arange(12, dtype=np.int32).reshape(4, 3), polygon_count=2)
    result = pipeline.refine_mesh(mesh, np.array([5, 9]))
    assert result.polygon_labels.tolist() == [5, 9]
    assert set(result.vertex_labels.tolist()) <= {5, 9}
    assert fake.calls[-1]["face_labels"].tolist() == [0, 0, 1, 1]
    assert len(result.curves) == 1 and result.curves[0]["points"].shape == (2, 3)
    with pytest.raises(ValueError, match="single segment"):
        pipeline.refine_mesh(mesh, np.array([5, 5]))
    with pytest.raises(ValueError, match="no face is labelled"):
        pipeline.refine_mesh(mesh, np.array([-1, -1]))
    with pytest.raises(ValueError, match="needs colours"):
        pipeline.refine_mesh(mesh, np.array([0, 1]), {"criterion": "colour"})
    with pytest.raises(ValueError, match="one label per polygon"):
        pipeline.refine_mesh(mesh, np.array([0, 1, 1]))
