"""Draco on the rate–distortion axis (shaperep.spectral.codec, the codec view): skipped
cleanly without DracoPy (a dependency since 17 Dec; an environment without it still runs)."""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import pytest

from shaperep.harness.request import RunRequest
from shaperep.harness.view_jobs import RD_COLUMNS, codec_job, rebuilt_from_connectivity
from shaperep.spectral import codec


def test_available_is_false_without_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "DracoPy", None)  # import fails as if not installed
    assert codec.available() is False


def test_a_decoder_from_faces_alone_rebuilds_only_a_connectivity_basis(sphere2):
    """Measured, not declared: the graph Laplacian's operator ignores the vertex positions,
    the LBO's does not, and a fitted basis never counts."""
    def request(method, **kw):
        return RunRequest.create("procedural:bumpy-sphere:2", method, 20, **kw)

    assert rebuilt_from_connectivity(request("graph-laplacian"), sphere2)
    assert not rebuilt_from_connectivity(request("lbo"), sphere2)
    assert not rebuilt_from_connectivity(request("interpolated", alpha="auto"), sphere2)


draco = pytest.importorskip("DracoPy")


def test_error_is_within_half_a_quantisation_step(sphere3):
    """Draco quantises each coordinate on the bounding cube (side = the largest extent) into
    2^b − 1 steps: every decoded coordinate is within half a step (plus float32 round-off)."""
    extent = float(np.ptp(sphere3.vertices, axis=0).max())
    for bits in (8, 11, 14):
        x_hat = codec.decoded_positions(sphere3, codec.encode(sphere3, bits))
        step = extent / (2**bits - 1)
        assert np.abs(x_hat - sphere3.vertices).max() <= 0.5 * step * (1 + 1e-3) + 1e-6 * extent


def test_nearest_decoded_point_is_the_vertex_own(sphere3):
    """Draco reorders the vertices; the nearest-point correspondence gives exactly the
    positions of an order-preserving encode."""
    x_hat = codec.decoded_positions(sphere3, codec.encode(sphere3, 10))
    kept = draco.decode(draco.encode(sphere3.vertices.astype(np.float32),
                                     sphere3.faces.astype(np.uint32), quantization_bits=10,
                                     compression_level=codec.COMPRESSION_LEVEL,
                                     preserve_order=True))
    np.testing.assert_array_equal(x_hat, np.asarray(kept.points, dtype=np.float64))


def test_more_bits_more_rate_less_error(sphere3):
    points = codec.draco_rate_distortion(sphere3, [8, 12, 16], ["area", "frobenius"])
    rates = [p.bits_per_vertex for p in points]
    errors = [p.errors["frobenius"] for p in points]
    assert rates == sorted(rates) and errors == sorted(errors, reverse=True)
    # each extra bit halves the step: 4 bits → the error ÷ ~16 (measured 15–17)
    assert 10 < errors[0] / errors[1] < 25 and 10 < errors[1] / errors[2] < 25
    # the connectivity estimate (1 bit per coordinate) is below every rate
    assert all(p.connectivity_bits < p.encoded_bits for p in points)
    assert points[0].encoded_bits == pytest.approx(8 * len(codec.encode(sphere3, 8)))


def test_codec_job_writes_rate_distortion_rows(sphere3, tmp_path):
    path = tmp_path / "mesh.npz"
    sphere3.save(path)
    frame = codec_job(path, "sphere", [8, 12], ["area"], tmp_path / "draco.csv")
    assert list(frame.columns) == RD_COLUMNS and len(frame) == 2
    assert set(frame["projection"]) == {"codec"} and set(frame["decoder_needs"]) == {"nothing"}
    back = pd.read_csv(tmp_path / "draco.csv")
    assert (back["bits_per_vertex"] * sphere3.n_vertices).round().tolist() == \
        back["entropy_bits"].tolist()


def test_figure_draws_the_codec_beside_the_spectral_codes(sphere3, tmp_path):
    from shaperep.harness.figures import rate_distortion_figure

    rows = codec_job(_saved(sphere3, tmp_path), "sphere", [8, 12], ["area"],
                     tmp_path / "draco.csv")
    spectral = rows.assign(method="lbo", projection="metric", k=30, bits=[4, 8],
                           connectivity_bits=0, decoder_needs="basis",
                           bits_per_vertex=[0.5, 1.5], mse=rows["mse"] * 10)
    table = pd.concat([spectral, rows], ignore_index=True)
    caption = rate_distortion_figure(table, "sphere", "area", ["lbo"], tmp_path / "rd.png",
                                     tmp_path / "rd.pdf", tmp_path / "rd.txt", {})
    assert (tmp_path / "rd.png").stat().st_size > 10_000
    low, high = rows.iloc[0], rows.iloc[1]
    assert (f"Draco at 8–12 bits per coordinate: {low['bits_per_vertex']:.1f}–"
            f"{high['bits_per_vertex']:.1f} bits/vertex") in caption
    assert "from the connectivity alone only for: none" in caption


def _saved(mesh, tmp_path):
    path = tmp_path / "mesh.npz"
    mesh.save(path)
    return path
