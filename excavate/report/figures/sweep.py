"""The parameter-exploration figure: volume against each swept setting, one line per terrain."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from excavate.report.figures.common import save_figure
from excavate.report.stats import is_finite
from excavate.report.sweep import SWEEP_RULE, SweepPoint

ERROR_BARS = ("std", "ci")


def plot_sweep(points: list[SweepPoint], out_dir: Path, error: str = "std") -> list[Path]:
    """One panel per swept parameter: mean volume (P-stops as 0) against the setting.

    Args:
        points: from :func:`excavate.report.sweep.build_sweep`.
        out_dir: folder for ``sweep.png`` and ``sweep.pdf``.
        error: ``std`` (sample std, ddof=1) or ``ci`` (95% bootstrap CI) error bars.

    Returns:
        The files written; empty when there are no points.

    Raises:
        ValueError: an unknown ``error``.
    """
    if error not in ERROR_BARS:
        raise ValueError(f"error must be one of {ERROR_BARS}, got {error!r}")
    if not points:
        return []
    parameters = list(dict.fromkeys(p.parameter for p in points))
    ncols = min(3, len(parameters))
    nrows = -(-len(parameters) // ncols)
    fig = Figure(figsize=(4.2 * ncols, 3.4 * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, parameter in zip(axes, parameters, strict=False):
        here = [p for p in points if p.parameter == parameter]
        categorical = any(isinstance(p.value, str) for p in here)
        labels = list(dict.fromkeys(str(p.value) for p in here))
        for series in dict.fromkeys((p.terrain, p.others) for p in here):
            line = [p for p in here if (p.terrain, p.others) == series]
            x = [labels.index(str(p.value)) if categorical else p.value for p in line]
            y = [p.volume_mean_cm3 for p in line]
            yerr = _errors(line, error)
            name = series[0] + "".join(f", {k.split('.')[-1]}={v}" for k, v in series[1])
            ax.errorbar(x, y, yerr=yerr, marker="o", capsize=3, lw=1.2, label=name)
        if categorical:
            ax.set_xticks(range(len(labels)), labels, rotation=30)
        ax.set_xlabel(parameter.split(".")[-1])
        ax.set_ylabel("volume (cm³)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[len(parameters) :]:
        ax.set_visible(False)
    bars = "± std (ddof=1)" if error == "std" else "with its 95% bootstrap CI"
    fig.suptitle(f"Parameter exploration: mean volume {bars}; {SWEEP_RULE}", fontsize=9)
    return save_figure(fig, out_dir, "sweep")


def _errors(line: list[SweepPoint], error: str) -> list[list[float]]:
    low, high = [], []
    for p in line:
        if error == "std":
            e = p.volume_std_cm3 if is_finite(p.volume_std_cm3) else 0.0
            low.append(e)
            high.append(e)
        else:
            ok = is_finite(p.volume_ci.low) and is_finite(p.volume_ci.high)
            low.append(p.volume_mean_cm3 - p.volume_ci.low if ok else 0.0)
            high.append(p.volume_ci.high - p.volume_mean_cm3 if ok else 0.0)
    return [low, high]
