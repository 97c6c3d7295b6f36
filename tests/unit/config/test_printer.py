"""The self-documenting configs: every key described, the printed YAML complete and
loading back to the config it was printed from, its comments from the models."""

from __future__ import annotations

import itertools
import re

import pytest

from granshock_cli import api
from granshock_cli import config as cfgmod
from granshock_cli.config import printer
from granshock_cli.config import sweep as grid

MODELS = {"pack": cfgmod.PackConfig, "shock": cfgmod.ShockConfig, "sweep": grid.SweepConfig}
COMMENTED_KEY = re.compile(r"^(\s*)# (\w+:( .*)?)$")


def load(kind: str, text: str):
    data = cfgmod.parse_yaml(text, f"printed {kind} config")
    return cfgmod.validate(MODELS[kind], data, f"printed {kind} config")


def expected(kind: str):
    return grid.example() if kind == "sweep" else printer.default_config(MODELS[kind])


def uncomment(text: str) -> str:
    """The printed config with every commented-out key (a preset's) written out."""
    lines = text.splitlines()
    out = lines[:1]
    for above, line in itertools.pairwise(lines):
        out.append(COMMENTED_KEY.sub(r"\1\2", line) if above.endswith("uncomment to fix it)")
                   else line)
    return "\n".join(out)


def prose(text: str) -> str:
    """The comments of a printed config as one line of text (wrapping undone)."""
    return " ".join(line.strip().removeprefix("#").strip() for line in text.splitlines()
                    if line.strip().startswith("#"))


def leaf_paths(data: dict, prefix: str = "") -> set[str]:
    out = set()
    for key, val in data.items():
        if isinstance(val, dict) and val and prefix + key != "base":
            out |= leaf_paths(val, f"{prefix}{key}.")
        else:
            out.add(prefix + key)
    return out


@pytest.mark.parametrize("cls", [cfgmod.PackConfig, cfgmod.ShockConfig, grid.SweepConfig,
                                 grid.Range])
def test_every_key_has_a_description(cls):
    assert printer.missing_descriptions(cls) == []


def test_a_key_without_description_is_found():
    from pydantic import BaseModel

    class Bare(BaseModel):
        x: int = 1

    assert printer.missing_descriptions(Bare) == ["x"]


@pytest.mark.parametrize("kind", list(MODELS))
def test_printed_config_loads_back_unchanged(kind):
    text = api.config_text(kind)
    cfg = load(kind, text)
    assert cfg.model_dump(mode="json") == expected(kind).model_dump(mode="json")
    assert printer.commented_yaml(cfg, printer.header(kind)) == text  # a fixed point


@pytest.mark.parametrize("kind", list(MODELS))
def test_printed_config_is_complete(kind):
    """Every key of the model is printed (commented or not), and written out they
    still give the same config."""
    text = uncomment(api.config_text(kind))
    data = cfgmod.parse_yaml(text, kind)
    fields = leaf_paths(expected(kind).model_dump(mode="python", round_trip=True))
    if kind == "pack" or kind == "shock":
        # left out of the resolved form of a disordered 2D scene
        fields |= {"scene.height", "scene.dimension"}
    if kind == "shock":
        fields |= {"integration.reduced_models",  # left out at its default, likewise
                   "integration.max_energy_error"}
    if any(f.startswith("minimize.") for f in fields):  # likewise
        fields |= {"minimize.newton", "minimize.stall_accept_factor", "minimize.push_off_skin"}
    assert leaf_paths(data) == fields
    cfg = cfgmod.validate(MODELS[kind], data, kind)
    assert cfg.model_dump(mode="json") == expected(kind).model_dump(mode="json")


def test_comments_give_meaning_unit_and_range():
    text = api.config_text("pack")
    lines = text.splitlines()
    i = lines.index("  skin: 0.1")
    assert lines[i - 1] == "  # Verlet list skin [d]; accepts a number > 0, <= 2"
    assert "# disordered: jammed amorphous packing" in text
    assert "accepts disordered | hexagonal | chain | fcc; required (no default)" in prose(text)


def test_dimension_is_printed_and_in_the_schema():
    """scene.dimension: printed with its values and default, and in the JSON Schema
    (where a config left out of the resolved form would otherwise go unseen)."""
    text = api.config_text("pack")
    lines = text.splitlines()
    assert "  dimension: 2" in lines
    assert "2: disks in a box walled in x" in prose(text)
    assert "Default 2 (fcc: 3); accepts 2 | 3 " in prose(text)
    schema = printer.json_schema(MODELS["pack"], "pack")
    scene = schema["$defs"]["Scene"]["properties"]
    assert scene["dimension"]["enum"] == [2, 3] and scene["dimension"]["default"] == 2
    assert "fcc" in scene["kind"]["enum"]


def test_keys_a_later_edit_would_fight_are_not_fixed():
    """Setting speed_ratio or a preset in the printed config works: a key whose
    default follows from others is printed null, a preset's key commented out."""
    text = api.config_text("shock")
    assert "\n  speed: null\n" in text and "\n  speed_ratio: null\n" in text
    assert "(null: the default, which follows from other keys: 0.001 here)" in prose(text)
    assert "\n  # dt_factor: 0.02\n" in text
    edited = text.replace("speed_ratio: null", "speed_ratio: 10.0").replace(
        "preset: default", "preset: fast")
    cfg = load("shock", edited)
    assert cfg.piston.speed_ratio == 10.0 and cfg.piston.speed is None
    assert cfg.integration.dt_factor == cfgmod.PRESETS["fast"]["integration"]["dt_factor"]
    fixed = text.replace("# dt_factor: 0.02", "dt_factor: 0.04").replace(
        "preset: default", "preset: fast")
    assert load("shock", fixed).integration.dt_factor == 0.04


def test_sweep_config_says_where_base_keys_are_documented():
    text = api.config_text("sweep")
    assert "`granshock config shock`" in text
    assert "base:\n  scene:\n    kind: disordered\n" in text


@pytest.mark.parametrize(("prop", "words"), [
    ({"type": "number", "exclusiveMinimum": 0.0, "maximum": 0.5}, "a number > 0, <= 0.5"),
    ({"type": "integer", "minimum": 2, "maximum": 2e7}, "an integer >= 2, <= 20000000"),
    ({"anyOf": [{"type": "number", "exclusiveMinimum": 0}, {"const": "auto"}]},
     "a number > 0 or auto"),
    ({"anyOf": [{"type": "string"}, {"type": "null"}]}, "text"),
    ({"enum": ["disk", "sphere"], "type": "string"}, "disk | sphere"),
])
def test_allowed_values_in_words(prop, words):
    assert printer.allowed(prop) == words


def test_unknown_kind_is_input_error():
    with pytest.raises(cfgmod.loading.InputError, match="config 'packing'"):
        api.config_text("packing")
