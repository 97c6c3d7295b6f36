"""The machine's calibration: read from the cache when it is this machine's, measured
again when the CPU, the version or the thread count differs (never measured here)."""

from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path

import pytest

from granshock_cli import __version__
from granshock_cli.experiment import calibration

THREADS = calibration.numba.config.NUMBA_NUM_THREADS


def here(**changes) -> calibration.Calibration:
    cal = calibration.Calibration(calibration.cpu_model(), __version__, THREADS, "then",
                                  step_ns=40.0, step_ns_parallel=25.0, record_ns=200.0,
                                  fire_ns=60.0, startup_s=2.0)
    return replace(cal, **changes)


@pytest.fixture
def measured(monkeypatch):
    """measure() replaced by a counter returning a fresh calibration of this machine."""
    calls = []

    def fake(dim=2):
        calls.append(1 if dim == 2 else dim)
        return here(measured_utc="now", step_ns=50.0 if dim == 2 else 120.0, dim=dim)

    monkeypatch.setattr(calibration, "measure", fake)
    return calls


def test_describe_says_the_throughput_of_one_thread():
    """40 ns a particle-step is 2.5e7 particle-steps a second."""
    text = here().describe()
    assert "2.5e+07 particle-steps/s on one thread" in text and "start-up 2.0 s" in text


def test_cpu_model_is_the_kernels_name_for_it():
    lines = Path("/proc/cpuinfo").read_text().splitlines() if Path("/proc/cpuinfo").exists() \
        else []
    names = [line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")]
    if not names:
        pytest.skip("no model name in /proc/cpuinfo")
    assert calibration.cpu_model().startswith(names[0])


def test_a_calibration_of_the_same_name_on_another_generation_is_measured_again(
        tmp_path, measured, monkeypatch):
    monkeypatch.setattr(calibration, "cpu_model",
                        lambda: "AMD EPYC (family 26, model 2, stepping 1)")
    old = here(cpu="AMD EPYC (family 25, model 17, stepping 1)")
    calibration.cache_path(tmp_path).write_text(json.dumps(asdict(old)))
    assert calibration.load(tmp_path).step_ns == 50.0 and measured == [1]


def test_a_cached_calibration_of_this_machine_is_used(tmp_path, measured):
    calibration.cache_path(tmp_path).write_text(json.dumps(asdict(here())))
    assert calibration.load(tmp_path) == here() and measured == []


@pytest.mark.parametrize("change", [{"cpu": "another cpu"}, {"granshock_version": "0.0.0"},
                                    {"threads": THREADS + 1}])
def test_another_machine_version_or_thread_count_is_measured_again(tmp_path, measured,
                                                                   change):
    calibration.cache_path(tmp_path).write_text(json.dumps(asdict(here(**change))))
    logs = []
    got = calibration.load(tmp_path, log=logs.append)
    assert measured == [1] and got.step_ns == 50.0
    assert json.loads(calibration.cache_path(tmp_path).read_text())["step_ns"] == 50.0
    assert "calibrating" in logs[0] and str(calibration.cache_path(tmp_path)) in logs[0]


def test_an_unreadable_cache_is_measured_and_replaced(tmp_path, measured):
    calibration.cache_path(tmp_path).write_text("{half a json")
    assert calibration.load(tmp_path).step_ns == 50.0 and measured == [1]
    assert calibration.load(tmp_path).step_ns == 50.0 and measured == [1]  # cached now
    assert [p.name for p in tmp_path.iterdir()] == ["calibration.json"]  # no temporary


def test_a_failed_measurement_is_not_cached(tmp_path, monkeypatch):
    """A zero cost (a timer that did not move) would price every run at nothing."""
    monkeypatch.setattr(calibration, "measure", lambda dim=2: here(record_ns=0.0))
    assert calibration.load(tmp_path).record_ns == 0.0
    assert not calibration.cache_path(tmp_path).exists()


def test_a_read_only_cache_still_gives_the_measurement(tmp_path, measured):
    blocked = tmp_path / "file_not_folder"
    blocked.write_text("")  # the cache folder cannot be made under a file
    assert calibration.load(blocked / "cache").step_ns == 50.0


def test_spheres_have_a_calibration_of_their_own(tmp_path, measured):
    """A 3D plan asks for the spheres' calibration: measured on spheres and cached
    beside the disks' (calibration_3d.json), never answered with the disks' file,
    and the disks' is not replaced by it; its description says spheres."""
    calibration.cache_path(tmp_path).write_text(json.dumps(asdict(here())))
    spheres = calibration.load(tmp_path, dim=3)
    assert measured == [3] and spheres.dim == 3 and spheres.step_ns == 120.0
    assert calibration.cache_path(tmp_path, 3).name == "calibration_3d.json"
    assert calibration.load(tmp_path, dim=3) == spheres and measured == [3]  # cached
    assert calibration.load(tmp_path) == here() and measured == [3]  # the disks' untouched
    assert "spheres" in spheres.describe() and "spheres" not in here().describe()
    # a file holding the disks' numbers under the spheres' name is measured again
    calibration.cache_path(tmp_path, 3).write_text(json.dumps(asdict(here())))
    assert calibration.load(tmp_path, dim=3).dim == 3 and measured == [3, 3]
