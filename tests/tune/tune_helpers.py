"""Helpers of the tuner tests: short scoops on the fake bed (a module of its own, not
``conftest``, so that a run of only some test folders imports the right one)."""

from __future__ import annotations

from excavate.config.loader import validate_raw

#: A short PDS scoop (about 2 s simulated) so a trial of two scoops takes a fraction of a second.
SHORT_SCOOP = {
    "depth_m": 0.07,
    "drag_length_m": 0.05,
    "penetrate_speed_m_s": 0.1,
    "drag_speed_m_s": 0.1,
    "scoop_duration_s": 0.2,
    "lift_height_m": 0.02,
    "lift_speed_m_s": 0.2,
}


def experiment(**fields):
    """A validated experiment with the short scoop; ``fields`` replace top-level sections."""
    raw = {
        "name": "t",
        "seed": 1,
        "trials": 2,
        "terrain": {"preset": "slate"},
        "scoop": dict(SHORT_SCOOP),
        "controller": {"type": "impedance"},
        **fields,
    }
    return validate_raw(raw, {}, [])
