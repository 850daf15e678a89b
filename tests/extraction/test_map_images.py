"""Reading map images as map_server does: colour means, alpha, PNM maxval, 16 bits."""

from __future__ import annotations

import warnings

import cv2
import numpy as np
import pytest
from PIL import Image

from extraction.images import read_image
from extraction.load import FREE, OCCUPIED, UNKNOWN, MapLoadError, load_map

# one row: black, unknown grey, near-white, red
RGB_ROW = np.array([[[0, 0, 0], [205, 205, 205], [254, 254, 254], [255, 0, 0]]], np.uint8)


def write_yaml(folder, image: str, **extra) -> str:
    lines = [f"image: {image}", "resolution: 0.05", "origin: [0.0, 0.0, 0.0]"]
    lines += [f"{k}: {v}" for k, v in extra.items()]
    path = folder / "map.yaml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def tile(row: np.ndarray) -> np.ndarray:
    """Three copies of a row, so the image passes the 3x3 minimum."""
    return np.repeat(row, 3, axis=0)


def test_rgb_png_is_the_mean_of_its_channels(tmp_path):
    Image.fromarray(tile(RGB_ROW)).save(tmp_path / "m.png")
    grey = read_image(tmp_path / "m.png")
    np.testing.assert_allclose(grey[0], [0, 205, 254, 85])


@pytest.mark.parametrize("mode", ["trinary", "scale"])
def test_opaque_rgba_png_reads_like_map_server(tmp_path, mode):
    """Alpha (opacity) is one more channel of the mean in trinary mode and left out in
    the others (ROS 1 map_server and nav2): an opaque grey 205 reads 217.5 (free) in
    trinary mode, 205 (unknown) in scale mode."""
    rgba = np.concatenate([RGB_ROW, np.full((1, 4, 1), 255, np.uint8)], axis=2)
    Image.fromarray(np.repeat(rgba, 3, axis=0)).save(tmp_path / "m.png")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        grey = read_image(tmp_path / "m.png", mode)
    expected = [63.75, 217.5, 254.25, 127.5] if mode == "trinary" else [0, 205, 254, 85]
    np.testing.assert_allclose(grey[0], expected)


def test_rgba_in_trinary_mode_warns_how_to_leave_alpha_out(tmp_path):
    rgba = np.concatenate([tile(RGB_ROW), np.full((3, 4, 1), 255, np.uint8)], axis=2)
    Image.fromarray(rgba).save(tmp_path / "m.png")
    with pytest.warns(UserWarning, match="mode: scale"):
        grid = load_map(write_yaml(tmp_path, "m.png"))
    assert grid.classes[0].tolist() == [OCCUPIED, FREE, FREE, UNKNOWN]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scale = load_map(write_yaml(tmp_path, "m.png", mode="scale"))
    assert scale.classes[0].tolist() == [OCCUPIED, UNKNOWN, FREE, OCCUPIED]


def test_rgb_and_bgr_channel_order_do_not_matter(tmp_path):
    """A colour PNG (Pillow, RGB) and the same picture as a PPM (OpenCV, BGR) agree."""
    Image.fromarray(tile(RGB_ROW)).save(tmp_path / "m.png")
    cv2.imwrite(str(tmp_path / "m.ppm"), tile(RGB_ROW)[:, :, ::-1])
    np.testing.assert_array_equal(read_image(tmp_path / "m.png"), read_image(tmp_path / "m.ppm"))


def test_grey_levels_stay_uint8(tmp_path):
    grey = np.array([[0, 100, 205, 254, 255]] * 3, np.uint8)
    cv2.imwrite(str(tmp_path / "m.pgm"), grey)
    Image.fromarray(np.dstack([grey] * 3)).save(tmp_path / "m.png")
    for name in ("m.pgm", "m.png"):
        out = read_image(tmp_path / name)
        assert out.dtype == np.uint8
        np.testing.assert_array_equal(out, grey)


def pgm(path, values: np.ndarray, maxval: int, ascii: bool = False) -> None:
    h, w = values.shape
    if ascii:
        rows = "\n".join(" ".join(map(str, row)) for row in values)
        path.write_text(f"P2\n{w} {h}\n{maxval}\n{rows}\n")
        return
    dtype = ">u2" if maxval > 255 else np.uint8
    path.write_bytes(f"P5\n{w} {h}\n{maxval}\n".encode() + values.astype(dtype).tobytes())


@pytest.mark.parametrize("ascii", [False, True], ids=["P5", "P2"])
@pytest.mark.parametrize("maxval", [100, 255, 1000, 65535])
def test_pgm_samples_are_scaled_by_the_header_maxval(tmp_path, maxval, ascii):
    values = np.array([[0, maxval // 2, maxval]] * 3)
    pgm(tmp_path / "m.pgm", values, maxval, ascii)
    out = read_image(tmp_path / "m.pgm")
    # OpenCV decodes 8-bit ASCII samples to whole grey levels already (rounded)
    atol = 0.5 if ascii and maxval <= 255 else 1e-3
    np.testing.assert_allclose(out[0], [0, 255 * (maxval // 2) / maxval, 255], atol=atol)
    grid = load_map(write_yaml(tmp_path, "m.pgm"))
    assert grid.classes[0].tolist() == [OCCUPIED, UNKNOWN, FREE]


def test_float_greys_are_classified_without_rounding(tmp_path):
    """A colour mean of 205.33 is free (occupancy 0.1948 < 0.196) although 205 is not."""
    Image.fromarray(np.array([[[205, 205, 206]] * 3] * 3, np.uint8)).save(tmp_path / "m.png")
    assert (load_map(write_yaml(tmp_path, "m.png")).classes == FREE).all()
    Image.fromarray(np.full((3, 3, 3), 205, np.uint8)).save(tmp_path / "m.png")
    assert (load_map(write_yaml(tmp_path, "m.png")).classes == UNKNOWN).all()


def test_image_field_naming_a_folder(tmp_path):
    (tmp_path / "m.pgm").mkdir()
    with pytest.raises(MapLoadError, match="a folder, not an image"):
        load_map(write_yaml(tmp_path, "m.pgm"))
    with pytest.raises(MapLoadError, match="is a folder"):
        load_map(tmp_path / "m.pgm")
