"""The reference table file: the paper's Table as data (``configs/reference/paper_table.yaml``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, PositiveInt, ValidationError, model_validator

from excavate.report.errors import ReportError

_Key = tuple[str, str]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class ReferenceSource(_Strict):
    """Where the reference numbers come from."""

    paper: str
    file: str
    table: str
    label: str | None = None
    note: str | None = None


class ReferenceCell(_Strict):
    """One cell of the reference table, exactly as printed."""

    method: str = Field(min_length=1)
    material: str = Field(min_length=1)
    volume_cm3_mean: float = Field(ge=0)
    volume_cm3_std: float = Field(ge=0)
    pstop_rate_pct: float = Field(ge=0, le=100)
    completion_pct: float = Field(ge=0, le=100)


class ReferenceTable(_Strict):
    """A reference table: its source, its scoop counts and its cells."""

    source: ReferenceSource
    scoops: PositiveInt
    scoops_per_material: dict[str, PositiveInt] = Field(default_factory=dict)
    cells: list[ReferenceCell] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique_cells(self) -> ReferenceTable:
        seen: set[_Key] = set()
        for cell in self.cells:
            key = (cell.method, cell.material)
            if key in seen:
                raise ValueError(f"cell {cell.method} on {cell.material} is given twice")
            seen.add(key)
        return self

    def scoops_for(self, material: str) -> int:
        """Scoops behind each cell on ``material``.

        Args:
            material: a material of the table.

        Returns:
            ``scoops_per_material[material]``, else ``scoops``.
        """
        return self.scoops_per_material.get(material, self.scoops)


def load_reference(path: Path) -> ReferenceTable:
    """Read and validate a reference table file.

    Args:
        path: a YAML file like ``configs/reference/paper_table.yaml``.

    Returns:
        The validated table.

    Raises:
        ReportError: an unreadable file, bad YAML, or a field that does not validate (each
            problem named by its path, e.g. ``cells[3] (impedance_pds on slate).volume_cm3_std``).
    """
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ReportError(f"cannot read the reference table {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ReportError(f"reference table {path} is not valid YAML: {exc}") from None
    try:
        return ReferenceTable.model_validate(raw)
    except ValidationError as exc:
        problems = [f"{_where(e['loc'], raw)}: {e['msg']}" for e in exc.errors()]
        raise ReportError(
            f"reference table {path}: {len(problems)} problem(s)\n  " + "\n  ".join(problems)
        ) from None


def _where(loc: tuple[Any, ...], raw: Any) -> str:
    """``cells[3] (impedance_pds on slate).volume_cm3_std`` for a validation error's location."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    if len(loc) >= 2 and loc[0] == "cells" and isinstance(loc[1], int):
        try:
            cell = raw["cells"][loc[1]]
            label = f" ({cell['method']} on {cell['material']})"
        except (KeyError, TypeError, IndexError):
            label = ""
        head = f"cells[{loc[1]}]"
        out = head + label + out[len(head) :]
    return out or "(top level)"
