"""The trajectory library: PDS with the swivel, twist and dive primitives (paper, Methodology).

``plan_scoop`` turns a :class:`~excavate.config.experiment.ScoopConfig` and a
:class:`~excavate.config.experiment.PrimitivesConfig` into a time-sampled :class:`Trajectory`.
Plotting and CSV export live in :mod:`excavate.trajectory.export` (not imported here, so the core
depends on numpy and scipy only).
"""

from excavate.trajectory.plan import PHASES, Trajectory, plan_scoop

__all__ = ["PHASES", "Trajectory", "plan_scoop"]
