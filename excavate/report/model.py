"""What one report holds, and the plain-text lines every format shares (failures, gaps, notes)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from excavate.report.ablation import AblationTable
from excavate.report.collect import Collection
from excavate.report.stops import StopTiming
from excavate.report.sweep import SweepPoint


@dataclass
class Report:
    """The built report: the merged runs, the ablation table, the sweep points, where the
    P-stops come (one row per cell of the table) and figures."""

    collection: Collection
    ablation: AblationTable
    sweep: list[SweepPoint]
    figures: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    stops: list[StopTiming] = field(default_factory=list)

    @property
    def all_notes(self) -> list[str]:
        """Notes of the merge, of the table and of its cells, then the report's own."""
        cell_notes = [
            f"{c.method} on {c.material}: {n}" for c in self.ablation.cells for n in c.notes
        ]
        return [*self.collection.notes, *self.ablation.notes, *cell_notes, *self.notes]

    @property
    def complete(self) -> bool:
        """True when every run is completed and no planned scoop is missing."""
        return (
            all(r.status == "completed" for r in self.collection.runs) and not self.missing_lines()
        )

    def failed_lines(self) -> list[str]:
        """One line per failed scoop: ``method on material: condition/trial (run): reason``."""
        return [
            f"{c.method} on {c.material}: {s.label} ({s.run_dir.name}): "
            f"{s.record.failure_reason or 'no reason recorded'}"
            for c in self.ablation.cells
            for s in c.failed
        ]

    def missing_lines(self) -> list[str]:
        """One line per condition of a run with planned scoops not recorded."""
        out = []
        for run in self.collection.runs:
            for c in run.completeness():
                if c.missing:
                    out.append(
                        f"{run.path.name}: {c.condition}: {c.recorded} of {c.expected} scoops "
                        f"recorded, {c.missing} missing"
                    )
        return out

    def status_lines(self) -> list[str]:
        """One line per run: its folder, status and recorded/expected scoop totals."""
        out = []
        for run in self.collection.runs:
            comp = run.completeness()
            recorded = sum(c.recorded for c in comp)
            known = [c.expected for c in comp if c.expected is not None]
            expected = str(sum(known)) if known else "?"
            out.append(f"{run.path}: {run.status}, {recorded} of {expected} scoops recorded")
        return out
