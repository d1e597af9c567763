"""Grains far from the scoop are frozen until it approaches.

A settled bed grain that the scoop is far from does not move, yet PyBullet spends as much time on
its contacts as on a disturbed grain's. At the start of a scoop every grain farther than
``activation_radius_m`` from the scoop is frozen: mass 0 (a static body, so its contacts with its
frozen neighbours are never computed) and asleep (so Bullet skips its AABB update and every pair
of two frozen grains). When the scoop first comes within the radius of a frozen grain, the grain
gets its mass back and never sleeps again, exactly as an unfrozen grain (Bullet's deactivation is
off for grains). Frozen grains do not move, so their positions are the restored bed's: the test
"is the scoop near?" is one numpy distance computation per control period, with no PyBullet call
per grain.
"""

from __future__ import annotations

import numpy as np
import pybullet as p


class GrainActivation:
    """Freezes the grains far from the scoop and thaws them as it approaches.

    Args:
        bodies: body ids of the grains.
        positions: (N, 3) their positions (the restored bed; every grain at rest).
        masses_kg: (N,) their masses.
        radius_m: the activation radius.
        client: PyBullet physics client id.
    """

    def __init__(
        self,
        bodies: list[int],
        positions: np.ndarray,
        masses_kg: np.ndarray,
        radius_m: float,
        client: int,
    ) -> None:
        self._bodies = np.asarray(bodies, dtype=np.int64)
        self._positions = np.asarray(positions, dtype=float)
        self._masses = np.asarray(masses_kg, dtype=float)
        self._r2 = radius_m * radius_m
        self._client = client
        self._frozen = np.zeros(0, dtype=np.int64)  # indices of the frozen grains

    @property
    def frozen_count(self) -> int:
        """How many grains are frozen now."""
        return len(self._frozen)

    def _near(self, indices: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Mask over ``indices``: within the radius of any of ``points`` (M, 3)."""
        rel = self._positions[indices, None, :] - points[None, :, :]
        return (np.einsum("nmk,nmk->nm", rel, rel) <= self._r2).any(axis=1)

    def freeze_far(self, points: np.ndarray) -> int:
        """Freeze every grain farther than the radius from all of ``points``.

        Args:
            points: (M, 3) world points on the scoop.

        Returns:
            The number of grains frozen.
        """
        everyone = np.arange(len(self._bodies))
        self._frozen = everyone[~self._near(everyone, points)]
        for body in self._bodies[self._frozen].tolist():
            p.changeDynamics(body, -1, mass=0.0, physicsClientId=self._client)
            p.changeDynamics(
                body, -1, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=self._client
            )
        return len(self._frozen)

    def thaw_near(self, points: np.ndarray) -> int:
        """Give back their mass to the frozen grains within the radius of any of ``points``.

        Args:
            points: (M, 3) world points on the scoop.

        Returns:
            The number of grains thawed.
        """
        if len(self._frozen) == 0:
            return 0
        near = self._near(self._frozen, points)
        if not near.any():
            return 0
        thawed = self._frozen[near]
        self._frozen = self._frozen[~near]
        for i in thawed.tolist():
            body = int(self._bodies[i])
            p.changeDynamics(body, -1, mass=float(self._masses[i]), physicsClientId=self._client)
            # DISABLE_SLEEPING alone: a WAKE_UP after it would re-enable Bullet's deactivation.
            p.changeDynamics(
                body,
                -1,
                activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                physicsClientId=self._client,
            )
        return len(thawed)
