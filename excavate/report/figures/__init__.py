"""The report's figures: parameter sweep, force/torque traces and strobe pictures."""

from excavate.report.figures.common import select_scoops
from excavate.report.figures.strobe import plot_strobe
from excavate.report.figures.sweep import plot_sweep
from excavate.report.figures.traces import plot_traces

__all__ = ["plot_strobe", "plot_sweep", "plot_traces", "select_scoops"]
