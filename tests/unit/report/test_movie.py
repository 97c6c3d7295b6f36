"""The report's movie: which run, which frames, the file (MP4 through the system's
ffmpeg or imageio-ffmpeg's, GIF through Pillow when neither runs) with the frame
count chosen, and a size of a few MB at most."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from granshock_cli import storage
from granshock_cli.report import data as rdata
from granshock_cli.report import movie


def test_frame_indices_spread_and_keep_the_ends():
    assert movie.frame_indices(12, 40) == list(range(12))
    idx = movie.frame_indices(101, 40)
    assert len(idx) == 40 and idx[0] == 0 and idx[-1] == 100
    assert idx == sorted(set(idx))
    steps = np.diff(idx)
    assert steps.max() - steps.min() <= 1  # evenly spread


def test_a_report_without_frames_says_why(make_data, make_run, monkeypatch):
    run = make_run("no_frames", v_S=0.2)
    monkeypatch.setattr(movie, "has_frames", lambda r: False)
    m = movie.build(make_data([run]), Path("/nonexistent"))
    assert m.file == "" and m.frames == 0
    assert "record.trajectory: true" in m.skipped


def test_the_run_with_frames_is_chosen(frames_run, tmp_path):
    run_path, _ = frames_run
    other = tmp_path / "other.h5"
    shutil.copyfile(run_path, other)
    data = rdata.load([other, run_path])
    # only the second has frames once the first is marked as without
    data.runs[0].data.frames_step = data.runs[0].data.frames_step[[0, -1]]
    assert movie.select(data).path == run_path


@pytest.fixture
def gif(frames_run, tmp_path, monkeypatch):
    monkeypatch.setattr(movie, "find_ffmpeg", lambda: None)  # no ffmpeg: the GIF path
    run_path, _ = frames_run
    return movie.build(rdata.load([run_path]), tmp_path), tmp_path, run_path


def test_gif_has_the_frames_chosen(gif):
    m, out, run_path = gif
    n_stored = len(storage.read_run(run_path).frames_step)
    assert (m.kind, m.file) == ("gif", "movie.gif")
    assert m.frames == min(n_stored, movie.MAX_FRAMES)
    with Image.open(out / m.file) as im:
        assert im.n_frames == m.frames
        assert im.size[0] <= movie.MAX_WIDTH and im.size[1] <= movie.MAX_HEIGHT
        assert im.size[0] % 2 == 0 and im.size[1] % 2 == 0
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert (first != last).any()
    print(f"movie: {m.frames} frames, {m.bytes / 1e6:.2f} MB")
    assert m.bytes == (out / m.file).stat().st_size < 3e6
    assert f"{m.frames} of the run's {n_stored} frames" in m.caption


def movie_files(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if "movie" in p.name)


def test_a_failing_ffmpeg_falls_back_to_gif(frames_run, tmp_path, monkeypatch):
    fake = tmp_path / "ffmpeg"
    fake.write_text("#!/bin/sh\necho 'Unknown encoder libx264' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setattr(shutil, "which", lambda name: str(fake))
    notes = []
    m = movie.build(rdata.load([frames_run[0]]), tmp_path, log=notes.append)
    assert m.kind == "gif" and movie_files(tmp_path) == ["movie.gif"]
    assert "Unknown encoder libx264" in notes[0]


def mp4_stream(path: Path) -> tuple[str, int]:
    """(codec, frame count) of a video, read back by the ffmpeg imageio-ffmpeg carries."""
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    n = sum(1 for _ in reader)
    return meta["codec"], n


def test_mp4_without_a_system_ffmpeg(frames_run, tmp_path, monkeypatch):
    """No ffmpeg on the path (as on CI): the MP4 comes from imageio-ffmpeg's binary."""
    monkeypatch.setattr(shutil, "which", lambda name: None)
    m = movie.build(rdata.load([frames_run[0]]), tmp_path)
    assert (m.kind, m.file) == ("mp4", "movie.mp4")
    assert movie_files(tmp_path) == ["movie.mp4"]
    codec, frames = mp4_stream(tmp_path / m.file)
    assert codec.startswith("h264") and frames == m.frames > 2
    assert "H.264" in m.caption
    print(f"movie: {m.frames} frames, {m.bytes / 1e6:.2f} MB (mp4)")


def test_without_any_ffmpeg_the_movie_is_a_gif(frames_run, tmp_path, monkeypatch):
    """Neither a system ffmpeg nor the imageio-ffmpeg package: find_ffmpeg says so."""
    import builtins

    real_import = builtins.__import__

    def no_imageio(name, *args, **kwargs):
        if name == "imageio_ffmpeg":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.setattr(builtins, "__import__", no_imageio)
    assert movie.find_ffmpeg() is None
    m = movie.build(rdata.load([frames_run[0]]), tmp_path)
    assert m.kind == "gif" and movie_files(tmp_path) == ["movie.gif"]


def test_a_hung_ffmpeg_falls_back_to_gif(frames_run, tmp_path, monkeypatch):
    fake = tmp_path / "ffmpeg"
    fake.write_text("#!/bin/sh\nexec sleep 30\n")
    fake.chmod(0o755)
    monkeypatch.setattr(shutil, "which", lambda name: str(fake))
    monkeypatch.setattr(movie, "ENCODER_TIMEOUT", 0.5)
    notes = []
    m = movie.build(rdata.load([frames_run[0]]), tmp_path, log=notes.append)
    assert m.kind == "gif" and m.frames > 2
    assert movie_files(tmp_path) == ["movie.gif"]  # no MP4, and no temporary left
    assert "did not finish in 0.5 s" in notes[0]


def still_region(image, frame: int = 0) -> np.ndarray:
    """Pixels of the grains ahead of the front early in the run (60-75 % of the width,
    the middle rows): at rest, so they should not change."""
    if isinstance(image, Path):
        with Image.open(image) as im:
            im.seek(frame)
            image = np.asarray(im.convert("RGB"))
    h, w, _ = image.shape
    return image[h // 3: 2 * h // 3, int(0.60 * w): int(0.75 * w)].astype(int)


def test_one_palette_keeps_grains_at_rest_the_same_colour(frames_run, tmp_path):
    """The GIF's one palette: grains at rest keep their pixels from frame to frame.
    A palette per frame (Pillow's default, what matplotlib's PillowWriter does) shifts
    them, which this check sees."""
    run = rdata.load([frames_run[0]]).runs[0]
    frames = list(movie.frames_rgb(run, [0, 1]))
    assert np.array_equal(still_region(frames[0]), still_region(frames[1]))  # drawn alike
    ours, per_frame = tmp_path / "ours.gif", tmp_path / "per_frame.gif"
    movie.write_gif(iter(frames), ours)
    images = [Image.fromarray(f) for f in frames]
    images[0].save(per_frame, save_all=True, append_images=images[1:], loop=0)
    assert np.array_equal(still_region(ours, 0), still_region(ours, 1))
    assert not np.array_equal(still_region(per_frame, 0), still_region(per_frame, 1))
