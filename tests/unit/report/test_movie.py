"""The report's movie: which run, which frames, the file (GIF through Pillow, MP4
through ffmpeg when it is there) with the frame count chosen, and a size of a
few MB at most."""

from __future__ import annotations

import shutil
import subprocess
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
    monkeypatch.setattr(shutil, "which", lambda name: None)  # no ffmpeg: the GIF path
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


@pytest.mark.skipif(shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None,
                    reason="ffmpeg is not on the path")
def test_mp4_with_ffmpeg(frames_run, tmp_path):
    m = movie.build(rdata.load([frames_run[0]]), tmp_path)
    assert (m.kind, m.file) == ("mp4", "movie.mp4")
    res = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                          "-show_entries", "stream=nb_read_frames,codec_name", "-of", "csv=p=0",
                          str(tmp_path / m.file)], capture_output=True, text=True, check=True)
    codec, frames = res.stdout.strip().split(",")
    assert codec == "h264" and int(frames) == m.frames
    print(f"movie: {m.frames} frames, {m.bytes / 1e6:.2f} MB (mp4)")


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
