"""benchmarks/figures.py (``make figures``): the paper's figure view of the anchor maps."""

from __future__ import annotations

from figures import main as figures


def test_figures_without_anchor_maps_one_line_exit_2(tmp_path, capfd):
    assert figures(["--anchors", str(tmp_path), "-o", str(tmp_path / "figs")]) == 2
    err = capfd.readouterr().err
    assert err.startswith("benchmarks/figures.py: error: no maps under ")
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "figs").exists()


def test_figures_of_one_map(tmp_path, capfd, anchors_dir):
    maps = tmp_path / "maps" / "grid"
    maps.mkdir(parents=True)
    for name in ("grid.yaml", "grid.pgm"):
        (maps / name).symlink_to(anchors_dir / "maps" / "grid" / name)
    assert figures(["--anchors", str(tmp_path), "-o", str(tmp_path / "figs")]) == 0
    out = capfd.readouterr().out
    assert out == f"{tmp_path / 'figs' / 'grid-graph.png'}: 21 vertices, 36 edges\n"
    assert (tmp_path / "figs" / "grid-graph.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
