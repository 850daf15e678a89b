"""Tests of the floor-plan generator behind the bundled maps."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import yaml

from extraction.floorplan import (
    BUNDLED_SEEDS,
    FREE_GREY,
    MAPS_DIR,
    NOMINAL_SIZE_M,
    OCCUPIED_GREY,
    PILLAR_M,
    STYLES,
    UNKNOWN_GREY,
    bundled_floor,
    draw_floor,
    main,
    write_ros_map,
)

RES = 0.05
SEEDS = range(8)
# Enough rooms that each style is "rooms off corridors", not a few halls.
MIN_ROOMS = {"office": 20, "campus": 20, "lab": 12}


def _components(mask: np.ndarray, connectivity: int):
    return cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=connectivity)


def _enclosed_obstacles(img: np.ndarray) -> np.ndarray:
    """Stats rows of the non-free regions (4-connected) that free space surrounds."""
    n, _, stats, _ = _components(img != FREE_GREY, 4)
    h, w = img.shape
    x, y, bw, bh = (stats[1:, k] for k in range(4))
    inside = (x > 0) & (y > 0) & (x + bw < w) & (y + bh < h)
    return stats[1:][inside]


@pytest.fixture(scope="module", params=STYLES)
def style(request) -> str:
    return request.param


@pytest.fixture(scope="module")
def floors(style) -> dict[int, np.ndarray]:
    return {seed: draw_floor(seed, style=style) for seed in SEEDS}


def test_deterministic_per_seed(style, floors):
    again = draw_floor(3, style=style)
    assert np.array_equal(again, floors[3])
    assert not np.array_equal(floors[3], floors[4])
    assert np.array_equal(draw_floor(3, style=style, width_m=None), again)


def test_size_and_values(style, floors):
    w_m, h_m = NOMINAL_SIZE_M[style]
    for img in floors.values():
        assert img.dtype == np.uint8
        assert img.shape == (round(h_m / RES), round(w_m / RES))
        assert set(np.unique(img).tolist()) == {FREE_GREY, OCCUPIED_GREY, UNKNOWN_GREY}


def test_free_space_is_one_region_inside_the_building(style, floors):
    for seed, img in floors.items():
        free = img == FREE_GREY
        n, _, _, _ = _components(free, 8)
        assert n == 2, f"seed {seed}: {n - 1} free regions"
        assert not (free[0].any() or free[-1].any() or free[:, 0].any() or free[:, -1].any())
        # The image border is unknown and free never touches unknown (an outer wall between).
        assert (img[0] == UNKNOWN_GREY).all() and (img[:, 0] == UNKNOWN_GREY).all()
        near_free = cv2.dilate(free.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        assert not (near_free & (img == UNKNOWN_GREY)).any()


def test_walls_are_at_least_15_cm_thick(style, floors):
    kernel = np.ones((3, 3), np.uint8)  # 3 px = 0.15 m
    for img in floors.values():
        occupied = (img == OCCUPIED_GREY).astype(np.uint8)
        opened = cv2.morphologyEx(occupied, cv2.MORPH_OPEN, kernel)
        assert np.array_equal(opened, occupied)


def test_pillars_and_a_corridor_loop(style, floors):
    lo, hi = (round(v / RES) for v in PILLAR_M)
    for seed, img in floors.items():
        obstacles = _enclosed_obstacles(img)
        bw, bh, area = obstacles[:, 2], obstacles[:, 3], obstacles[:, 4]
        pillar = (bw == bh) & (bw >= lo) & (bw <= hi) & (area == bw * bh)
        assert pillar.sum() >= 2, f"seed {seed}: {pillar.sum()} pillars"
        # A wall block with free space all around it: some corridor goes round it.
        assert (area > 4 * hi * hi).any(), f"seed {seed}: no loop"


def test_rooms_behind_doors(style, floors):
    """Closing every gap narrower than 1.2 m (the doors) leaves the rooms as separate regions."""
    kernel = np.ones((round(1.2 / RES),) * 2, np.uint8)
    for seed, img in floors.items():
        free = (img == FREE_GREY).astype(np.uint8)
        eroded = cv2.erode(free, kernel)
        n, _, _, _ = _components(eroded, 8)
        assert n - 1 >= MIN_ROOMS[style], f"seed {seed}: {n - 1} regions"
        # Corridors (>= 1.6 m) survive it, and so does a corridor loop round a hole.
        _, hierarchy = cv2.findContours(eroded, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
        assert hierarchy is not None and (hierarchy[0][:, 3] >= 0).any(), f"seed {seed}: no loop"


def test_other_resolutions_and_sizes():
    for style in STYLES:
        img = draw_floor(5, style=style, resolution=0.1)
        w_m, h_m = NOMINAL_SIZE_M[style]
        assert img.shape == (round(h_m / 0.1), round(w_m / 0.1))
        assert _components(img == FREE_GREY, 8)[0] == 2
    big = draw_floor(0, style="office", width_m=50, height_m=30)
    assert big.shape == (600, 1000)
    assert _components(big == FREE_GREY, 8)[0] == 2


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown floor style"):
        draw_floor(0, style="castle")
    for style in STYLES:
        with pytest.raises(ValueError, match="too small"):
            draw_floor(0, style=style, width_m=10, height_m=8)
    with pytest.raises(ValueError, match="resolution"):
        draw_floor(0, resolution=0)


def test_write_ros_map_round_trip(tmp_path):
    img = draw_floor(0, style="lab")
    path = write_ros_map(img, tmp_path / "out", "lab0", 0.05, origin=(-1.5, 2.0))
    assert path == tmp_path / "out" / "lab0.yaml"
    assert sorted(p.name for p in path.parent.iterdir()) == ["lab0.pgm", "lab0.yaml"]
    meta = yaml.safe_load(path.read_text())
    assert meta == {
        "image": "lab0.pgm",
        "resolution": 0.05,
        "origin": [-1.5, 2.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    pgm = path.parent / "lab0.pgm"
    assert pgm.read_bytes().startswith(b"P5\n600 400\n255\n")
    assert np.array_equal(cv2.imread(str(pgm), cv2.IMREAD_UNCHANGED), img)
    # Overwriting leaves no temporary files behind.
    write_ros_map(img, tmp_path / "out", "lab0", 0.05)
    assert sorted(p.name for p in path.parent.iterdir()) == ["lab0.pgm", "lab0.yaml"]


def test_write_ros_map_rejects_bad_input(tmp_path):
    with pytest.raises(ValueError, match="uint8"):
        write_ros_map(np.zeros((4, 4), np.float32), tmp_path, "m", 0.05)
    with pytest.raises(ValueError, match="name"):
        write_ros_map(np.zeros((4, 4), np.uint8), tmp_path, "a/b", 0.05)
    assert list(tmp_path.iterdir()) == []


def test_main_writes_the_three_maps(tmp_path, capsys):
    assert main(["--out", str(tmp_path)]) == 0
    for name in STYLES:
        meta = yaml.safe_load((tmp_path / name / f"{name}.yaml").read_text())
        assert meta["image"] == f"{name}.pgm" and meta["resolution"] == 0.05
        img = cv2.imread(str(tmp_path / name / f"{name}.pgm"), cv2.IMREAD_UNCHANGED)
        assert np.array_equal(img, draw_floor(BUNDLED_SEEDS[name], style=name))
    assert "office.yaml" in capsys.readouterr().out


@pytest.mark.parametrize("name", STYLES)
def test_bundled_maps_are_up_to_date(name):
    """extraction/maps/<name>/ holds exactly what ``python -m extraction.floorplan`` writes."""
    folder = MAPS_DIR / name
    meta = yaml.safe_load((folder / f"{name}.yaml").read_text())
    assert meta["image"] == f"{name}.pgm" and meta["resolution"] == RES
    assert meta["origin"] == [0.0, 0.0, 0.0] and meta["negate"] == 0
    img = cv2.imread(str(folder / meta["image"]), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(img, bundled_floor(name)), "run: python -m extraction.floorplan"
