"""Summary ordering and the plain-data form of summaries."""

from __future__ import annotations

import json
import math

import numpy as np

from granshock_cli.summary import SHOCK_KEYS, ordered, plain


def test_ordered_puts_the_public_keys_first_and_keeps_the_rest():
    summary = {"zeta": 1, "v_S": 0.2, "profile": [1, 2], "piston_speed": 0.01}
    out = ordered(summary, SHOCK_KEYS)
    assert list(out) == ["piston_speed", "v_S", "zeta", "profile"]
    assert list(ordered(summary, SHOCK_KEYS, scalars_only=True)) == [
        "piston_speed", "v_S", "zeta"]


def test_plain_is_valid_strict_json():
    data = {"a": np.float64(0.5), "b": np.int64(3), "c": [np.nan, math.inf, 1.0],
            "d": (np.bool_(True),), 4: {"e": -math.inf}}
    out = plain(data)
    text = json.dumps(out, allow_nan=False)  # raises on NaN or inf
    assert json.loads(text) == {"a": 0.5, "b": 3, "c": [None, None, 1.0], "d": [True],
                                "4": {"e": None}}
    assert type(out["b"]) is int and type(out["d"][0]) is bool


def test_every_public_key_has_a_meaning_and_a_unit():
    """The reference page is generated from these: a key added to a list without a
    meaning or a unit would fail the docs build; this says so in the fast suite."""
    from granshock_cli import storage, summary

    keys = (summary.PACK_KEYS + summary.SHOCK_KEYS + summary.SWEEP_KEYS
            + summary.SWEEP_COLLAPSE_KEYS)
    assert sorted(k for k in keys if k not in summary.MEANINGS) == []
    no_unit = [k for k in keys if storage.UNITS.get(k, summary.MEANINGS[k][0]) is None]
    assert no_unit == []
    assert [k for k in keys if not summary.MEANINGS[k][1].strip()] == []

