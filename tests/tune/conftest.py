"""Shared fixtures of the tuner tests: short scoops on the fake bed."""

from __future__ import annotations

import pytest
from tune_helpers import SHORT_SCOOP


@pytest.fixture
def short_raw():
    """The short scoop as config data, for tests that write YAML files."""
    return dict(SHORT_SCOOP)
