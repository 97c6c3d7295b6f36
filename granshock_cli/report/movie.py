"""A movie of a shock for the report: the grains of a run with trajectory frames
(``record.trajectory``) coloured by u_x / u_P, with the piston and the front;
spheres in their section by the mid-plane z = Lz / 2
(:func:`~granshock_cli.report.run_figures.plane_view`).

MP4 (H.264) through ffmpeg: the system's when it is on the path, else the
binary the imageio-ffmpeg wheel carries (a dependency, so every install has
one); an animated GIF through Pillow (which matplotlib depends on) when
neither runs. The size is kept to a few MB: at most
:data:`MAX_FRAMES` frames spread over the stored ones, at most :data:`MAX_WIDTH`
x :data:`MAX_HEIGHT` pixels, and the GIF in one palette of :data:`COLOURS`
colours for every frame (the grains ahead of the front do not change, and
Pillow stores only what changed); matplotlib's PillowWriter, a palette per
frame, made a file nearly three times the size and grains at rest changed colour
between frames. The sizes are in docs/report.md.
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

from granshock_cli import atomic
from granshock_cli.export.frames import open_source
from granshock_cli.report import run_figures as rf
from granshock_cli.report.data import ReportData, Run, pick_typical, reliable

MAX_FRAMES = 40  # frames in a movie, spread evenly over the run's stored frames
FPS = 8  # frames per second
MAX_WIDTH, MAX_HEIGHT = 800, 600  # [px]
COLOURS = 64  # of the GIF's one palette
ENCODER_TIMEOUT = 120  # [s]
# each frame's title: the time in the unit d sqrt(rho/E*) and the front's position
TITLE = r"$t = {t:.0f}\ d\,\sqrt{{\rho/E^*}}$, front at $x = {x:.1f}\,d$"

NO_FRAMES = ("no run has trajectory frames: give one record.trajectory: true (frames every "
             "record.trajectory_every records) and run it again")


class EncoderError(Exception):
    """ffmpeg refused (no H.264 encoder, ...): the movie is written as a GIF instead."""


@dataclass
class Movie:
    """The report's movie (or why there is none): file name relative to the report,
    its frame count and size [bytes]."""

    title: str
    caption: str = ""
    file: str = ""
    kind: str = ""  # "mp4" or "gif"
    frames: int = 0
    bytes: int = 0
    skipped: str = ""


def has_frames(run: Run) -> bool:
    """More frames than the initial and final states every run file holds."""
    return len(run.data.frames_step) > 2


def select(data: ReportData) -> Run | None:
    """The run the movie shows: among runs with trajectory frames, the one Fig. 2
    would pick (a reliable run near M = 1.5 at the middle delta0), else the first."""
    runs = [r for r in data.runs if has_frames(r)]
    if not runs:
        return None
    analysed = [r for r in runs if np.isfinite(r.get("v_S"))]
    return pick_typical(reliable(analysed)[0]) or runs[0]


def frame_indices(n_stored: int, n_max: int = MAX_FRAMES) -> list[int]:
    """At most ``n_max`` of ``n_stored`` frames, evenly spread, the first and last kept."""
    if n_stored <= n_max:
        return list(range(n_stored))
    return sorted({round(i * (n_stored - 1) / (n_max - 1)) for i in range(n_max)})


def figure_size(run: Run) -> tuple[tuple[float, float], int]:
    """(size [in], dpi) of the frames: at most MAX_WIDTH x MAX_HEIGHT pixels with the
    labels and colour bar, the box drawn to scale at up to 20 px per diameter; even
    pixel counts (H.264's 4:2:0 needs them)."""
    box = run.data.box
    dpi, margin_x, margin_y = 100, 120, 90
    px_per_d = min((MAX_WIDTH - margin_x) / box.lx, (MAX_HEIGHT - margin_y) / box.ly, 20.0)
    width = px_per_d * box.lx + margin_x
    height = px_per_d * box.ly + margin_y
    return (2 * (width // 2) / dpi, 2 * (height // 2) / dpi), dpi


def _front_at(run: Run, step: int) -> float:
    steps = run.data.series["step"]
    i = min(int(np.searchsorted(steps, step)), len(steps) - 1)
    return float(run.data.series["front"][i])


def frames_rgb(run: Run, indices: list[int]):
    """The movie's frames as (H, W, 3) uint8 arrays, drawn one at a time."""
    src = open_source(run.path)
    size, dpi = figure_size(run)
    fig, ax = plt.subplots(figsize=size, dpi=dpi, layout="constrained")
    u_p = run.get("piston_speed")
    coll = rf.grain_collection(ax, src.radius, np.zeros((src.n_particles, 2)), src.box)
    fig.colorbar(coll, ax=ax, label=r"$u_x/u_P$", pad=0.01, fraction=0.03, aspect=8)
    piston = ax.axvline(src.box.x_lo, color="0.15", lw=3)
    ax.axvline(src.box.x_hi, color="0.15", lw=1.5)  # the far wall
    front = ax.axvline(src.box.x_lo, color="k", lw=1.2, ls="--")
    title = ax.set_title(TITLE.format(t=0.0, x=0.0))
    fig.canvas.draw()
    fig.set_layout_engine("none")  # laid out once: the frames do not jitter
    try:
        for frame in src.frames(indices):
            pos, radius = rf.plane_view(frame.pos, src.radius, src.box)
            coll.set_offsets(pos)
            if src.dimension == 3:  # the spheres the mid-plane cuts change frame to frame
                coll.set_widths(2 * radius)
                coll.set_heights(2 * radius)
            coll.set_array(np.clip(frame.vel[:, 0] / u_p, -0.5, 2.0))
            piston.set_xdata([frame.piston_x] * 2)
            x_front = _front_at(run, frame.step)
            front.set_xdata([x_front] * 2)
            title.set_text(TITLE.format(t=frame.time, x=x_front))
            fig.canvas.draw()
            yield np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    finally:
        plt.close(fig)


def write_gif(frames, path: Path) -> int:
    """An animated GIF in one palette for every frame (fixed colours, small files)."""
    images = [Image.fromarray(f) for f in frames]
    both = np.concatenate([np.asarray(images[0]), np.asarray(images[-1])], axis=0)
    palette = Image.fromarray(both).quantize(colors=COLOURS, method=Image.Quantize.MEDIANCUT)
    quantized = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    with open(path, "wb") as out:
        quantized[0].save(out, format="GIF", save_all=True, append_images=quantized[1:],
                          duration=round(1000 / FPS), loop=0)
    return len(quantized)


def find_ffmpeg() -> str | None:
    """The system's ffmpeg, else imageio-ffmpeg's own binary, else None."""
    exe = shutil.which("ffmpeg")
    if exe:
        return exe
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:  # a platform the wheel has no binary for
        return None


def write_mp4(frames, path: Path, ffmpeg: str) -> int:
    """H.264 through ffmpeg, the frames piped raw."""
    frames = list(frames)
    h, w, _ = frames[0].shape
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
           "-s", f"{w}x{h}", "-r", str(FPS), "-i", "-", "-an", "-c:v", "libx264",
           "-pix_fmt", "yuv420p", "-crf", "28", "-movflags", "+faststart", "-f", "mp4",
           str(path)]
    try:  # a hung encoder must not hang the report
        res = subprocess.run(cmd, input=b"".join(f.tobytes() for f in frames),
                             capture_output=True, check=False, timeout=ENCODER_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise EncoderError(f"ffmpeg did not finish in {ENCODER_TIMEOUT} s") from None
    if res.returncode != 0:
        raise EncoderError(f"ffmpeg failed: {res.stderr.decode(errors='replace').strip()}")
    return len(frames)


def caption(run: Run, n: int, n_stored: int, kind: str) -> str:
    what = ("H.264" if kind == "mp4" else f"GIF, {COLOURS} colours")
    return (f"{run.path.name}: M = {run.get('mach'):.2f}, delta0 = {run.get('delta0'):.3g}, "
            f"u_P = {run.get('piston_speed'):.3g}. Grains coloured by u_x/u_P (0 to 1.5), the "
            f"piston (thick line) and the front (dashed); {n} of the run's {n_stored} "
            f"frames at {FPS} per second ({what}).{rf.section_note(run.data.box)}")


def build(data: ReportData, out: Path, log=None) -> Movie:
    """The movie of :func:`select`'s run into ``out`` (movie.mp4 or movie.gif), or a
    Movie that says why there is none."""
    title = "Movie of the shock"
    run = select(data)
    if run is None:
        return Movie(title, skipped=NO_FRAMES)
    n_stored = len(run.data.frames_step)
    indices = frame_indices(n_stored)
    ffmpeg = find_ffmpeg()
    kind = "mp4" if ffmpeg else "gif"
    path = Path(out) / f"movie.{kind}"
    try:
        with atomic.atomic_path(path) as tmp:
            frames = frames_rgb(run, indices)
            n = write_mp4(frames, tmp, ffmpeg) if ffmpeg else write_gif(frames, tmp)
    except EncoderError as exc:
        (log or (lambda msg: None))(f"movie: {exc}; writing a GIF instead")
        kind, path = "gif", Path(out) / "movie.gif"
        with atomic.atomic_path(path) as tmp:
            n = write_gif(frames_rgb(run, indices), tmp)
    return Movie(title, caption(run, n, n_stored, kind), path.name, kind, n,
                 path.stat().st_size)

