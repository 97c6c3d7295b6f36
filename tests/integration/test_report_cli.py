"""``granshock report``: every figure from a small real sweep and from a single run,
well-formed HTML that references only files that exist, and a real browser."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.axes
import pytest
from typer.testing import CliRunner

from granshock_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
ALL = {"fig2", "snapshot", "fig3", "fig5", "c0", "ustar", "fig6", "fig7", "fig8", "fig9",
       "fig10", "fig11", "fig12"}


def tiny_sweeps(tmp: Path) -> tuple[Path, Path]:
    dis = tmp / "dis.yaml"
    dis.write_text("""
base:
  scene: {kind: disordered, n_particles: 500, aspect_ratio: 10.0, seed: 4}
  record: {n_records: 100}
axes:
  target.delta0: [3.0e-4, 2.0e-3]
  piston.speed_ratio: [0.5, 5.0, 40.0]
""")
    cry = tmp / "cry.yaml"
    cry.write_text("""
base:
  scene: {kind: hexagonal, n_particles: 600, aspect_ratio: 10.0}
  target: {delta0: 0.0}
  piston: {speed: 1.0e-3}
axes:
  dissipation.eta: [0.0, 0.02, 0.25]
""")
    for cfg in (dis, cry):
        res = runner.invoke(app, ["sweep", str(cfg), "-o", str(tmp / cfg.stem), "-q",
                                  "--workers", "2"])
        assert res.exit_code == 0, res.output
    return tmp / "dis", tmp / "cry"


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    dis, cry = tiny_sweeps(tmp)
    out = tmp / "report"
    res = runner.invoke(app, ["report", str(dis), str(cry), "-o", str(out), "--json", "-q"])
    assert res.exit_code == 0, res.output
    return out, json.loads(res.stdout), dis


class Collect(HTMLParser):
    """Well-formedness check: every non-void element closed, in order."""

    VOID = frozenset({"meta", "img", "br", "hr", "link", "input"})

    def __init__(self):
        super().__init__()
        self.stack, self.refs, self.errors = [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("src", "href"):
            if key in a:
                self.refs.append(a[key])
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> does not close <{self.stack[-1] if self.stack else ''}>")
        else:
            self.stack.pop()


def test_every_figure_from_a_small_sweep(report_dir):
    out, summary, _ = report_dir
    assert set(summary["figures"]) == ALL and summary["skipped"] == {}
    for name in ALL:
        for ext in ("png", "pdf"):
            assert (out / f"{name}.{ext}").stat().st_size > 1000, name


def test_html_is_well_formed_and_self_contained(report_dir):
    out, _, _ = report_dir
    page = (out / "report.html").read_text()
    p = Collect()
    p.feed(page)
    assert not p.errors and not p.stack
    assert p.refs
    for ref in p.refs:
        assert "://" not in ref and not ref.startswith("/"), ref  # nothing outside the dir
        assert (out / ref).exists(), ref
    for needle in ("Exponents", "c0 ~ delta0^a", "Provenance", "git_revision", "Runs",
                   "The paper, line by line", "u_P* ~ delta0^b: b ",
                   "The crystal without dissipation rings behind the front"):
        assert needle in page
    md = (out / "report.md").read_text()
    for ref in re.findall(r"\]\(([^)]+)\)", md):
        assert (out / ref).exists()


def test_figures_from_a_single_run(report_dir, tmp_path):
    _, _, dis = report_dir
    run = sorted((dis / "runs").glob("*.h5"))[0]
    res = runner.invoke(app, ["report", str(run), "-o", str(tmp_path / "one"), "--json", "-q"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert {"fig2", "snapshot", "fig6", "fig10", "fig11", "fig12"} <= set(s["figures"])
    # the ones that need a sweep or a crystal say so instead
    assert {"fig3", "fig5", "c0", "ustar", "fig9"} <= set(s["skipped"])
    assert all(s["skipped"].values())
    page = (tmp_path / "one" / "report.html").read_text()
    assert "skipped" in page
    # a run without trajectory frames has no movie, and the report says why
    assert s["movie"] is None and "record.trajectory: true" in s["movie_skipped"]
    assert "Movie of the shock: none (no run has trajectory frames" in page
    # the paper's statements that need a sweep say so rather than vanish
    assert "not measured: needs a sweep over delta0 and u_P (collapse.json)" in page


def test_every_figure_of_a_real_sweep_passes_the_figure_check(report_dir):
    """The checks of tests/unit/report/figcheck.py on the figures of real runs: data in
    every panel, labelled axes, the caption's letters those drawn, clear insets."""
    import matplotlib.pyplot as plt

    from granshock_cli.report import data as rdata
    from granshock_cli.report import figures
    from tests.unit.report.figcheck import problems

    _, _, dis = report_dir
    d = rdata.load([dis, dis.parent / "cry"])
    for spec in figures.SPECS:
        variant, chosen = figures.resolve(spec, d)
        assert not isinstance(chosen, figures.Skip), spec.name
        fig, caption = figures.render(variant, chosen)
        assert problems(fig, caption) == [], spec.name
        plt.close(fig)


def test_the_theory_figures_follow_the_runs(report_dir, tmp_path):
    """Figs. 11 and 12 of two reports of different runs differ, and say where they stand."""
    from granshock_cli.report import data as rdata

    out, _, dis = report_dir
    md = (out / "report.md").read_text()
    assert "at the Fig. 2 run's delta0" in md and "drawn at a default" not in md
    shown = rdata.pick_typical(rdata.load([dis]).disordered).path
    run = next(p for p in sorted((dis / "runs").glob("*.h5")) if p.name != shown.name)
    res = runner.invoke(app, ["report", str(run), "-o", str(tmp_path / "one"), "--json", "-q"])
    assert res.exit_code == 0, res.output
    for name in ("fig11", "fig12"):
        assert (out / f"{name}.png").read_bytes() != (tmp_path / "one" / f"{name}.png"
                                                       ).read_bytes(), name


def test_report_of_nothing_is_an_input_error(tmp_path):
    res = runner.invoke(app, ["report", str(tmp_path)])
    assert res.exit_code == 2 and "not a sweep directory" in res.stderr


def test_figure_functions_take_and_return_an_axes(report_dir):
    import matplotlib.pyplot as plt

    from granshock_cli.report import data as rdata
    from granshock_cli.report import run_figures as rf
    from granshock_cli.report import sweep_figures as sf
    from granshock_cli.report import theory_figures as tf

    _, _, dis = report_dir
    d = rdata.load([dis])
    run = rdata.pick_typical(d.disordered)
    calls = [lambda ax: rf.plot_profiles(run, "pressure", ax), lambda ax: rf.plot_front(run, ax),
             lambda ax: rf.plot_shape(run, ax), lambda ax: rf.plot_roughness([run], ax),
             lambda ax: sf.plot_speed(d.disordered, d.collapse, ax),
             lambda ax: sf.plot_collapse(d.disordered, d.collapse, ax),
             lambda ax: sf.plot_hugoniot(d.disordered, ax),
             lambda ax: sf.plot_dyakov(d.collapse, ax), lambda ax: tf.plot_potential(ax=ax)]
    for call in calls:
        fig, ax = plt.subplots()
        assert call(ax) is ax
        plt.close(fig)
    assert isinstance(tf.plot_potential(), matplotlib.axes.Axes)
    plt.close("all")


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_renders_in_a_real_browser(report_dir):
    """Headless Chromium loads the page from disk; every image decodes."""
    exe = chromium()
    if exe is None:
        pytest.skip("chromium not installed (.ci/run installs it with apt)")
    out, _, _ = report_dir
    probe = out / "_probe.html"
    probe.write_text((out / "report.html").read_text().replace(
        "</body>", "<script>window.addEventListener('load', () => {document.body.setAttribute("
        "'data-images', JSON.stringify([...document.images].map(i => [i.getAttribute('src'), "
        "i.complete, i.naturalWidth])));});</script></body>"))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run",
             f"--user-data-dir={out / '_chrome'}", "--virtual-time-budget=15000"]
    dom = subprocess.run([exe, *flags, "--dump-dom", probe.as_uri()], capture_output=True,
                         text=True, timeout=120)
    m = re.search(r"data-images=\"([^\"]*)\"", dom.stdout)
    assert m, dom.stderr[-2000:]
    images = json.loads(m.group(1).replace("&quot;", '"'))
    assert len(images) == len(ALL)
    for src, complete, width in images:
        assert complete and width > 0, src
    shot = out / "screenshot.png"
    subprocess.run([exe, *flags, "--window-size=1280,4000", f"--screenshot={shot}",
                    (out / "report.html").as_uri()], capture_output=True, timeout=120)
    assert shot.stat().st_size > 10_000


def frame_count(path: Path) -> int:
    """Frames of the movie, read by Pillow (GIF) or by the ffmpeg imageio-ffmpeg
    carries (MP4: decoded and counted; no ffprobe needed)."""
    if path.suffix == ".gif":
        from PIL import Image

        with Image.open(path) as im:
            return im.n_frames
    import imageio_ffmpeg

    return imageio_ffmpeg.count_frames_and_secs(str(path))[0]


def test_movie_of_a_run_with_frames(frames_run, tmp_path):
    """The report of a run with trajectory frames has the movie, the page embeds it,
    the Markdown links it, with the frame count the report chose."""
    from granshock_cli.report.movie import MAX_FRAMES
    from granshock_cli.storage import read_run

    run_path, _ = frames_run
    out = tmp_path / "report"
    res = runner.invoke(app, ["report", str(run_path), "-o", str(out), "--json", "-q"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    movie = Path(s["movie"])
    assert movie.parent == out and movie.suffix in (".gif", ".mp4") and not s["movie_skipped"]
    n_stored = len(read_run(run_path).frames_step)
    assert s["movie_frames"] == min(n_stored, MAX_FRAMES) == frame_count(movie)
    assert s["movie_bytes"] == movie.stat().st_size < 3e6
    page = (out / "report.html").read_text()
    tag = f'<video src="{movie.name}"' if movie.suffix == ".mp4" else f'<img src="{movie.name}"'
    assert f'<figure id="movie">{tag}' in page
    p = Collect()
    p.feed(page)
    assert not p.errors and movie.name in p.refs
    assert f"]({movie.name})" in (out / "report.md").read_text()
