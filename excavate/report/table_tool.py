"""The command line shared by the per-row analysis tables (``loads``, ``progress``).

Each is ``python -m excavate.report.<table> RUN_DIR...``: the runs are merged as for the ablation
table, the table is printed in Markdown, and a folder that is not a run, or runs with no scoop
yet, exit 2 with the reason on stderr.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from excavate.report.collect import Collection, load_runs
from excavate.report.errors import ReportError

Row = TypeVar("Row")


def run_table_tool(
    argv: list[str] | None,
    description: str,
    rows: Callable[[Collection], list[Row]],
    render: Callable[[list[Row]], str],
) -> int:
    """Parse ``RUN_DIR...``, merge the runs and print their table.

    Args:
        argv: the arguments (None: the process's).
        description: the tool's one-line help.
        rows: the table's rows of a collection (none when the runs hold no scoop that ran).
        render: the rows in Markdown.

    Returns:
        The exit status: 0, or 2 on a bad run or no scoop.
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("run_dirs", nargs="+", type=Path, help="run folders (merged)")
    args = parser.parse_args(argv)
    try:
        found = rows(load_runs(args.run_dirs))
        if not found:
            raise ReportError("no scoop recorded yet in " + ", ".join(map(str, args.run_dirs)))
        print(render(found), end="")
    except ReportError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0
