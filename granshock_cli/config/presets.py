"""Presets: named settings of the accuracy knobs, ``preset: fast | default | precise``.

A preset fills in the knobs it governs where the config does not set them: a
key given explicitly always wins, and the resolved config (what every output
file records) shows the values the preset chose. ``default`` sets nothing, so
it is the behaviour of a config without a preset, bit for bit.

The values are measured (``make accuracy``, benchmarks/results/accuracy.json;
docs/validation.md, "Presets", quotes the errors and costs):

* ``fast``: a quarter of default's steps (dt_factor 0.08), half the records and a
  narrower activation margin;
* ``precise``: a quarter of default's dt (0.005), half-width bins, twice the
  records, a wider activation margin and a ten times tighter packing.
"""

from __future__ import annotations

PRESETS: dict[str, dict[str, dict]] = {
    "fast": {
        "integration": {"dt_factor": 0.08},
        "record": {"n_records": 100},
        "activation": {"margin": 5.0},
    },
    "default": {},
    "precise": {
        "integration": {"dt_factor": 0.005},
        "record": {"n_records": 400, "bin_width": 0.5},
        "activation": {"margin": 30.0},
        "minimize": {"force_tol": 1e-10},
    },
}

NAMES = tuple(PRESETS)


def fill(data, sections: tuple[str, ...]):
    """``data`` (raw config data) with the chosen preset's values put in where the
    config leaves them out; only ``sections`` (those the model has) are filled.

    Anything that is not a mapping is returned untouched, for the model's own
    validation to reject; an unknown preset name is left for the model too.
    """
    if not isinstance(data, dict):
        return data
    knobs = PRESETS.get(data.get("preset", "default"))
    if not knobs:
        return data
    out = dict(data)
    for section, values in knobs.items():
        if section not in sections:
            continue
        given = out.get(section)
        if given is None:
            given = {}
        if not isinstance(given, dict):
            continue  # an already built section model, or bad input the model reports
        out[section] = {**values, **given}
    return out
