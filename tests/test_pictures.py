"""Pictures: rope drawings and state graphs (look at them in docs/; these check they are made)."""

import json

import pytest

from knotasp.cli import main

pytest.importorskip("matplotlib")


def test_draw_writes_a_png(tmp_path, capsys):
    out = tmp_path / "overhand.png"
    assert main(["draw", "overhand", "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_graph_png_and_svg_with_a_highlighted_plan(tmp_path, capsys):
    png, svg = tmp_path / "g.png", tmp_path / "g.svg"
    args = [
        "graph",
        "overhand",
        "--one-hand",
        "--fix-left",
        "--png",
        str(png),
        "--svg",
        str(svg),
        "--highlight-plan",
        "1",
        "--json",
    ]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert "plans" not in data and data["counts"]["states"] == 4
    assert png.read_bytes()[:4] == b"\x89PNG"
    text = svg.read_text()
    assert text.count("#c8501e") >= 3  # three knotted states carry their rope drawings (the fourth is straight)
    assert text.count("#d62728") >= 3 + 4  # the plan's three steps and four states in the highlight colour
    for name in ("S1", "S2", "S3", "S4", "UO_IV(3,right)"):
        assert f">{name}<" in text


def test_highlight_plan_out_of_range_is_a_usage_error(tmp_path, capsys):
    assert (
        main(
            ["graph", "overhand", "--one-hand", "--fix-left", "--png", str(tmp_path / "g.png"), "--highlight-plan", "2"]
        )
        == 2
    )
    assert "there is only 1 plan" in capsys.readouterr().err


def test_picture_format_must_be_png_or_svg(tmp_path, capsys):
    assert main(["graph", "overhand", "--png", str(tmp_path / "g.jpg")]) == 2
    assert "pictures are .png or .svg" in capsys.readouterr().err


def test_videos_are_written_as_mp4_and_gif_without_a_system_ffmpeg(tmp_path):
    """The camera frames of a run: MP4 through the ffmpeg of the imageio-ffmpeg wheel, GIF through imageio."""
    np = pytest.importorskip("numpy")
    imageio = pytest.importorskip("imageio.v2")
    from knotasp.runners.demos import write_video

    frames = [(np.full((800, 800, 3), 40 * k, np.uint8), f"step {k} | seen E_l-E_r") for k in range(4)]
    for suffix in (".mp4", ".gif"):
        path = tmp_path / f"run{suffix}"
        write_video(frames, str(path))
        assert len(imageio.mimread(path)) == 4
