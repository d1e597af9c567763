"""Shared fixtures of the report tests: synthetic run folders (``report_helpers``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from report_helpers import BASE, BEST, Spec, write_run


@pytest.fixture
def make_run(tmp_path: Path) -> Callable[..., Path]:
    """``make_run(name, specs, trials, status=...)`` writes a run under tmp_path/name."""

    def make(name: str, specs: list[Spec], trials: int, status: str = "completed") -> Path:
        return write_run(tmp_path / name, specs, trials, status, name)

    return make


@pytest.fixture
def ablation_run(make_run: Callable[..., Path]) -> Path:
    """A completed run on pebbles: BASE with 5 scoops, BEST with 4 plus one failed."""
    return make_run("ablation", [BASE, BEST], trials=5, status="completed")
