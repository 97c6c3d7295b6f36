"""The Python API gives what the command line prints, and the README's example runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from granshock_cli import api
from granshock_cli.cli import app
from granshock_cli.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
VARYING = {"output", "wall_seconds", "particle_steps_per_second", "packing"}
PACK = {"scene": {"kind": "disordered", "n_particles": 250, "seed": 5},
        "target": {"delta0": 2e-3}}


def cli_json(*args):
    res = runner.invoke(app, [*(str(a) for a in args), "--json", "-q", "--threads", "1"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def same(a: dict, b: dict):
    assert list(a) == list(b)
    for k in a:
        if k not in VARYING:
            assert a[k] == b[k], k


def test_pack_shock_and_analyze_match_the_cli_key_by_key(tmp_path):
    cfg = tmp_path / "pack.yaml"
    cfg.write_text(json.dumps(PACK))  # JSON is YAML
    same(cli_json("pack", cfg, "-o", tmp_path / "cli.h5"),
         api.pack(cfg, tmp_path / "api.h5", threads=1))
    run_cfg = tmp_path / "run.yaml"
    run_cfg.write_text(json.dumps({"packing": "cli.h5", "piston": {"speed_ratio": 8.0},
                                   "analysis": {"c0": "theory"}}))
    s_cli = cli_json("shock", run_cfg, "-o", tmp_path / "cli_run.h5")
    s_api = api.shock(run_cfg, tmp_path / "api_run.h5", threads=1)
    same(s_cli, s_api)
    json.dumps(s_api, allow_nan=False)  # plain JSON data, as --json prints
    a_cli = cli_json("analyze", tmp_path / "cli_run.h5", "--c0", "0.2")
    same(a_cli, api.analyze(tmp_path / "api_run.h5", c0=0.2))


def test_a_config_may_be_a_dict_or_the_model(tmp_path):
    from granshock_cli import config as cfgmod

    model = cfgmod.validate(cfgmod.PackConfig, PACK, "test")
    a = api.pack(PACK, tmp_path / "a.h5", threads=1)
    b = api.pack(model, tmp_path / "b.h5", threads=1)
    c = api.pack(model, tmp_path / "c.h5", overrides=["target.delta0=4e-3"], threads=1)
    assert a["config_hash"] == b["config_hash"] != c["config_hash"]
    with pytest.raises(InputError, match=r"scene\.n_particles"):
        api.pack({"scene": {"kind": "chain", "n_particles": "many"}}, tmp_path / "d.h5")


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("## From Python", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GRANSHOCK_CACHE", str(tmp_path / "cache"))
    exec(compile(readme_example(), "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert re.search(r"v_S = 0\.\d+", out) and "M against the 1D chain" in out
    assert (tmp_path / "run.h5").exists() and (tmp_path / "packing.h5").exists()
