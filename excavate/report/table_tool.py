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

from excavate.report.collect import Collection, load_runs
from excavate.report.errors import ReportError


def run_table_tool(
    argv: list[str] | None, description: str, table: Callable[[Collection], str]
) -> int:
    """Parse ``RUN_DIR...``, merge the runs and print ``table`` of them.

    Args:
        argv: the arguments (None: the process's).
        description: the tool's one-line help.
        table: the Markdown table of a collection; it returns "" when the runs hold no row.

    Returns:
        The exit status: 0, or 2 on a bad run or no scoop.
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("run_dirs", nargs="+", type=Path, help="run folders (merged)")
    args = parser.parse_args(argv)
    try:
        text = table(load_runs(args.run_dirs))
        if not text:
            raise ReportError("no scoop recorded yet in " + ", ".join(map(str, args.run_dirs)))
        print(text, end="")
    except ReportError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0
