"""The one exception the report raises for a request it cannot honour."""

from __future__ import annotations


class ReportError(Exception):
    """A report that cannot be built: unreadable runs, conflicting configs, unknown names.

    The message is meant for the user as is; the CLI prints it and exits with status 2.
    """
