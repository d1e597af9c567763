"""Settings of the kinematic rehearsal backend (``backend: {type: kinematic}``)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict


class KinematicBackendConfig(BaseModel):
    """No terrain, no arm dynamics: the tip goes exactly where it is commanded and feels no load.

    For rehearsing a campaign in seconds (configs, trajectories, run folders, resume, reports)
    before spending simulator or robot time. Its records say ``backend: kinematic`` and hold no
    volume; they are not results.
    """

    model_config = ConfigDict(extra="forbid")

    type: Literal["kinematic"] = "kinematic"
