"""Terminal progress of a run (rich): one bar per condition with ETA and a live P-stop count,
and the per-condition summary table at the end."""

from __future__ import annotations

import math
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from excavate.config.experiment import Experiment
from excavate.records import STATUS_OK, ScoopRecord


class RunProgress:
    """Progress bars for :func:`excavate.runner.run_experiment`."""

    def __init__(self, console: Console, experiment: Experiment) -> None:
        self.console = console
        self.experiment = experiment
        self._progress = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("P-stops {task.fields[pstops]}  failed {task.fields[failed]}"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=console,
            transient=False,
        )
        self._tasks: dict[str, Any] = {}
        self._overall: Any = None

    def start(self, tasks: list[Any], skipped_records: list[ScoopRecord]) -> None:
        """Show a bar per condition, counting scoops recorded before (resume)."""
        self._progress.start()
        per_condition: dict[str, int] = {}
        for t in tasks:
            per_condition[t.condition] = per_condition.get(t.condition, 0) + 1
        self._overall = self._progress.add_task("[bold]all", total=len(tasks), pstops=0, failed=0)
        for name, total in per_condition.items():
            self._tasks[name] = self._progress.add_task(name, total=total, pstops=0, failed=0)
        for r in skipped_records:
            self.advance(r)

    def advance(self, record: ScoopRecord) -> None:
        """Count one finished scoop."""
        for task_id in (self._tasks.get(record.condition), self._overall):
            if task_id is None:
                continue
            fields = self._progress.tasks[task_id].fields
            self._progress.update(
                task_id,
                advance=1,
                pstops=fields["pstops"] + int(record.pstop),
                failed=fields["failed"] + int(record.status != STATUS_OK),
            )

    def stop(self) -> None:
        """Close the bars."""
        self._progress.stop()

    def print_summary(self, outcome: Any) -> None:
        """The per-condition table: volume mean ± std, P-stop rate, completion."""
        table = Table(title=f"{self.experiment.name}: {outcome.run_dir}")
        for col in (
            "condition",
            "terrain",
            "scoops",
            "failed",
            "volume (cm³)",
            "P-stop (%)",
            "completion (%)",
        ):
            table.add_column(col, justify="left" if col in ("condition", "terrain") else "right")
        for row in outcome.summary:
            table.add_row(
                row["condition"],
                row["terrain"],
                str(row["scoops"]),
                str(row["failed"]),
                f"{_fmt(row['volume_cm3_mean'])} ± {_fmt(row['volume_cm3_std'])}",
                _fmt(row["pstop_rate_pct"], 0),
                _fmt(row["completion_pct_mean"], 0),
            )
        self.console.print(table)
        self.console.print(
            f"{outcome.status}: {outcome.ran} scoop(s) run, {outcome.skipped} kept from before. "
            f"Volume: {outcome.summary[0]['volume_method'] if outcome.summary else 'held_bulk'} (held in the scoop). "
            f"Records: {outcome.run_dir}",
            highlight=False,
        )


def _fmt(x: float, digits: int = 1) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"
