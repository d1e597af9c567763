"""A real UR5e over RTDE (ur_rtde 1.6.5): the :class:`~excavate.backends.base.Backend` for hardware.

Safety design (see ``docs/hardware.md``):

* every servo target passes :func:`~excavate.backends.ur5e.safety.check_command` (workspace box,
  step, speed, rotation) *before* it is sent; every moveL target passes the workspace check;
* a lost link (a client exception, ``isConnected()`` False, or no new RTDE sample for
  ``stale_data_timeout_s``) stops the arm and raises :class:`ConnectionLostError`, which stops
  the run; so does an emergency stop, a safeguard stop or a fault;
* the wrench is watched against the condition's P-stop loads and a protective stop is triggered
  on the controller when they are exceeded (UR's safety system has a force limit but no torque
  limit at the tool);
* after a protective stop the backend waits ``pstop_unlock_wait_s`` (UR: at least 5 s), unlocks
  through the dashboard, restarts the control script and lifts the tool straight up; a failure
  of any step raises :class:`ConnectionLostError`;
* :meth:`UR5eBackend.disconnect` always sends servoStop and stopScript, in ``finally`` blocks;
  the runner calls it on every exit path, including Ctrl-C.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from typing import Any

import dashboard_client
import numpy as np
import rtde_control
import rtde_receive

from excavate.backends.base import (
    GUARD_CONTACT_READINGS,
    Backend,
    BackendError,
    ConnectionLostError,
    Observation,
    SafetyViolationError,
    ScoopSetup,
)
from excavate.backends.ur5e.safety import (
    SafetyLimits,
    check_command,
    check_pose_valid,
    check_workspace,
)
from excavate.backends.ur5e.volume import VolumeMeter
from excavate.config.experiment import PStopLimits
from excavate.config.ur5e import UR5eBackendConfig
from excavate.geometry import pose_from_xyz_rotvec, pose_to_xyz_rotvec, so3_log
from excavate.protective_stop import lag_blend, lag_step

_log = logging.getLogger(__name__)

#: safety_status_bits (RTDE guide): bit 2 is a protective stop.
PROTECTIVE_STOP_BIT = 1 << 2
#: Bits that end the run: 4 safeguard stop, 5 system e-stop, 6 robot e-stop, 7 e-stop,
#: 8 violation, 9 fault.
_RUN_ENDING_BITS = {
    4: "safeguard stop",
    5: "system emergency stop",
    6: "robot emergency stop",
    7: "emergency stop",
    8: "safety violation",
    9: "safety fault",
}
_POLL_S = 0.002
_ARRIVED_M = 0.002
_ARRIVED_RAD = 0.01
_MOVE_MARGIN_S = 3.0
_UNLOCK_RETRY_S = 0.25
#: The tool counts as at rest once its target speed (``target_TCP_speed``, not the noisy actual
#: one) is below this.
_STILL_M_S = 1e-4


class UR5eBackend(Backend):
    """A UR5e arm commanded by servoL at 500 Hz through ur_rtde.

    Args:
        config: the experiment's ``backend`` section.
        limits: the condition's protective-stop loads (watched in :meth:`read`).
        volume_meter: measures each scoop's volume (default: operator prompt, plus the camera if
            ``config.camera`` is set).
    """

    def __init__(
        self,
        config: UR5eBackendConfig,
        limits: PStopLimits,
        volume_meter: VolumeMeter | None = None,
    ) -> None:
        self.config = config
        self.pstop_limits = limits
        self.safety = SafetyLimits.from_config(config, self.control_period_s)
        self.volume_meter = volume_meter or VolumeMeter(config.camera)
        self._control: Any = None
        self._receive: Any = None
        self._dashboard: Any = None
        self._last_command: np.ndarray | None = None
        self._t_cycle: Any = None
        self._pstop_seen_at: float | None = None
        self._over_limit_since: float | None = None
        self._software_pstop = False
        # The software P-stop's force estimate: actual_TCP_force through pstop_load_time_constant_s
        self._force_estimate = np.zeros(3)
        self._load_estimate_t: float | None = None
        self._last_timestamp = -1.0
        self._last_timestamp_wall = 0.0

    # ----------------------------------------------------------------------- connection

    def connect(self) -> None:
        """Connect RTDE receive, RTDE control and the dashboard; set the TCP and the payload;
        start the camera if one is configured.

        Raises:
            ConnectionLostError: the controller (or the camera) cannot be reached or refuses the
                setup; everything opened so far is closed again.
        """
        if self._control is not None:
            return
        host = self.config.host
        try:
            self._receive = rtde_receive.RTDEReceiveInterface(host)
            self._control = rtde_control.RTDEControlInterface(host)
            self._dashboard = dashboard_client.DashboardClient(host)
            self._dashboard.connect()
            self._apply_tool_settings()
            self.volume_meter.open()
        except (RuntimeError, BackendError) as exc:
            self.disconnect()
            raise ConnectionLostError(f"cannot set up the UR5e at {host}: {exc}") from exc
        self._last_timestamp_wall = time.monotonic()

    def _apply_tool_settings(self) -> None:
        """setTcp and setPayload (again after every script restart: they belong to the program)."""
        c = self.config
        if not self._control.setTcp(list(c.tcp_offset_m_rad)):
            raise BackendError("the controller refused setTcp")
        if not self._control.setPayload(c.payload_kg, list(c.payload_cog_m)):
            raise BackendError("the controller refused setPayload")

    def disconnect(self) -> None:
        """servoStop, stopScript, then close every client. Never raises; safe to call twice."""
        control, receive, dashboard = self._control, self._receive, self._dashboard
        self._control = self._receive = self._dashboard = None
        try:
            if control is not None:
                try:
                    control.servoStop(self.config.stop_deceleration_m_s2)
                finally:
                    control.stopScript()
        except Exception as exc:  # noqa: BLE001 - keep closing; the arm stops when the link ends
            _log.warning("stopping the arm on disconnect failed: %s", exc)
        finally:
            for name, client in (("control", control), ("receive", receive)):
                _close(name, client, lambda c: c.disconnect())
            _close("dashboard", dashboard, _disconnect_dashboard)
            self.volume_meter.close()

    # ----------------------------------------------------------------------- one scoop

    def prepare_scoop(self, setup: ScoopSetup) -> Observation:
        """Recover if needed, go up, across to the approach pose, zero the F/T sensor there (in
        the air), slowly down to the start (stopping on contact if ``approach_stop_force_n`` is
        set).

        Args:
            setup: the scoop's start pose and region.

        Returns:
            The first reading. The sensor was zeroed in the air, so it holds whatever load the
            descent met (the simulator's reading does the same).

        Raises:
            SafetyViolationError: the approach or start pose is outside the workspace.
            ConnectionLostError: the link is gone or a recovery failed.
            BackendError: a protective stop or a refusal during the moves.
        """
        self._require_connected()
        start = np.array(setup.start_pose, dtype=float)
        approach = start.copy()
        approach[2, 3] += self.config.approach_height_m
        for pose in (start, approach):
            check_pose_valid(pose)
            check_workspace(pose[:3, 3], self.safety)
        if self._is_pstopped():
            self._recover()
        elif not self._control.isProgramRunning():
            self._restart_script(time.monotonic() + self.config.pstop_recovery_timeout_s)
        current = self._actual_pose()
        if current[2, 3] < approach[2, 3]:  # up first, never across through the bed
            lifted = current.copy()
            lifted[2, 3] = approach[2, 3]
            # Not watched, as in withdraw(): a scoop that failed pressed into a stone may still
            # read its load here, and straight up is away from it.
            self._move_linear(lifted, self.config.approach_speed_m_s, watch_loads=False)
        self._move_linear(approach, self.config.approach_speed_m_s)
        self.volume_meter.begin(setup)
        self._call(self._control.zeroFtSensor, "zeroFtSensor")
        self._over_limit_since = None
        self._force_estimate, self._load_estimate_t = np.zeros(3), None  # the scoop's arm at rest
        self._move_linear(
            start, self.config.descend_speed_m_s, stop_force_n=self.config.approach_stop_force_n
        )
        obs = self.read()
        gap_m = float(obs.pose[2, 3] - start[2, 3])
        if gap_m > self.config.approach_stop_max_gap_m:
            raise BackendError(
                f"the guarded descent touched {gap_m * 1e3:.1f} mm above the start pose, more "
                f"than approach_stop_max_gap_m ({self.config.approach_stop_max_gap_m * 1e3:.0f} "
                "mm): the scoop is not started"
            )
        self._last_command = obs.pose.copy()
        self._t_cycle = self._control.initPeriod()
        return obs

    def read(self) -> Observation:
        """The latest pose, wrench and protective-stop state from RTDE.

        The wrench is ``actual_TCP_force``. UR's script manual (``get_tcp_force``) describes it
        as the external wrench at the TCP, forces along and torques about the axes of the robot
        base frame, computed from the joint-torque error and compensated for the payload. That
        is our convention already (the environment's wrench on the tool, world frame, about the
        tip) when the world frame is the robot base frame and the TCP is set to the scoop tip,
        so it is used as is: no frame change and no sign flip.

        Returns:
            The observation (controller timestamp, 4x4 pose, wrench, P-stop flag).

        Raises:
            ConnectionLostError: the link is gone or stale, or the controller reports an
                emergency stop, safeguard stop or fault (the arm is stopped first).
        """
        return self._observe(watch_loads=True)

    def _observe(self, watch_loads: bool) -> Observation:
        """:meth:`read`, with the software P-stop on or off (off while withdrawing)."""
        r = self._receive
        try:
            if r is None or not r.isConnected():
                raise ConnectionLostError("the RTDE receive link to the UR5e is gone")
            timestamp = r.getTimestamp()
            pose6 = r.getActualTCPPose()
            wrench = np.array(r.getActualTCPForce(), dtype=float)
            bits = int(r.getSafetyStatusBits())
        except ConnectionLostError:  # a BackendError, so a RuntimeError: catch it first
            self._stop_after_failure()
            raise
        except RuntimeError as exc:
            self._stop_after_failure()
            raise ConnectionLostError(f"reading from the UR5e failed: {exc}") from exc
        self._check_fresh(timestamp)
        judged = self._follow_load(float(timestamp), wrench)
        ending = [name for bit, name in _RUN_ENDING_BITS.items() if bits & (1 << bit)]
        if ending:
            self._stop_after_failure()
            raise ConnectionLostError(f"the controller reports: {', '.join(ending)}")
        pstop = bool(bits & PROTECTIVE_STOP_BIT) or self._software_pstop
        if watch_loads and not pstop:
            pstop = self._watch_loads(judged)
        if pstop and self._pstop_seen_at is None:
            self._pstop_seen_at = time.monotonic()
        return Observation(
            t_s=float(timestamp), pose=pose_from_xyz_rotvec(pose6), wrench=wrench, pstop=pstop
        )

    def command(self, pose: np.ndarray) -> None:
        """Check ``pose``, send it with servoL, and wait for the start of the next period.

        Args:
            pose: 4x4 tip pose target.

        Raises:
            SafetyViolationError: the pose failed a check; it was not sent and the arm stopped.
            ConnectionLostError: the client failed or the control script is not running.
        """
        self._require_connected()
        assert self._last_command is not None, "prepare_scoop must come first"
        try:
            check_command(pose, self._last_command, self.safety)
        except SafetyViolationError:
            self.halt()
            raise
        c = self.config
        control = self._control
        try:
            sent = control.servoL(
                pose_to_xyz_rotvec(pose).tolist(),
                c.max_tip_speed_m_s,
                c.move_acceleration_m_s2,
                self.control_period_s,
                c.servo_lookahead_s,
                c.servo_gain,
            )
            if not sent and not self._is_pstopped():
                raise ConnectionLostError(
                    "the controller refused servoL without a protective stop: its control script "
                    "is not running (stopped from the teach pendant?)"
                )
            control.waitPeriod(self._t_cycle)
            self._t_cycle = control.initPeriod()
        except ConnectionLostError:  # a RuntimeError too: catch it first
            self._stop_after_failure()
            raise
        except RuntimeError as exc:
            self._stop_after_failure()
            raise ConnectionLostError(f"sending servoL to the UR5e failed: {exc}") from exc
        self._last_command = np.array(pose, dtype=float)

    def halt(self) -> None:
        """servoStop now (refused, harmlessly, while protective-stopped).

        Raises:
            ConnectionLostError: the client failed.
        """
        if self._control is None:
            return
        try:
            self._control.servoStop(self.config.stop_deceleration_m_s2)
        except RuntimeError as exc:
            raise ConnectionLostError(f"servoStop failed: {exc}") from exc

    def withdraw(self, lift_m: float) -> None:
        """Recover from the protective stop per UR's rules, then lift the tool by ``lift_m``.

        Args:
            lift_m: vertical lift, metres.

        Raises:
            ConnectionLostError: recovery or the lift failed (the run stops for the operator).
        """
        try:
            self._require_connected()
            if self._is_pstopped():
                self._recover()
            target = self._actual_pose()
            target[2, 3] += lift_m
            # Still in contact: the load may be over the limits until the tool is out, so only
            # the controller's own safety system watches the lift.
            self._move_linear(target, self.config.approach_speed_m_s, watch_loads=False)
        except ConnectionLostError:
            raise
        except BackendError as exc:
            raise ConnectionLostError(
                f"withdrawing after the protective stop failed: {exc}"
            ) from exc

    def measure_volume(self) -> dict[str, float | None]:
        """The operator's figure and, with a camera, the height-map difference (cm^3).

        Returns:
            ``{"operator": ..., "camera_heightmap": ...}``, None where not measured.
        """
        return self.volume_meter.measure()

    # ----------------------------------------------------------------------- helpers

    def _require_connected(self) -> None:
        if self._control is None or self._receive is None:
            raise ConnectionLostError("the UR5e backend is not connected")

    def _call(self, fn: Callable[..., bool], name: str, *args: Any) -> None:  # noqa: ANN401
        """Call a blocking client command; False or an exception is an error."""
        try:
            ok = fn(*args)
        except RuntimeError as exc:
            self._stop_after_failure()
            raise ConnectionLostError(f"{name} failed: {exc}") from exc
        if not ok:
            raise BackendError(f"the controller refused {name}")

    def _actual_pose(self) -> np.ndarray:
        """The measured pose (a position read: the software P-stop is not applied)."""
        return self._observe(watch_loads=False).pose.copy()

    def _check_fresh(self, timestamp: float) -> None:
        now = time.monotonic()
        if timestamp != self._last_timestamp:
            self._last_timestamp, self._last_timestamp_wall = timestamp, now
        elif now - self._last_timestamp_wall > self.config.stale_data_timeout_s:
            self._stop_after_failure()
            raise ConnectionLostError(
                f"no new RTDE sample from the UR5e for {now - self._last_timestamp_wall:.3f} s"
            )

    def _follow_load(self, timestamp: float, wrench: np.ndarray) -> np.ndarray:
        """The load the software P-stop judges for this reading (every read, watched or not).

        With ``pstop_load_time_constant_s`` of 0 (the default) it is the reading itself. Otherwise
        the force follows ``actual_TCP_force`` through a first-order lag of that time constant,
        discretised exactly over the controller time since the last new sample
        (:func:`~excavate.protective_stop.lag_step`), as the simulator's emulated stop reads the
        tool's load; the torque is judged on the reading of the instant, since this stop is the
        only tool-torque limit on the arm. A reading that is not finite is judged as it is (it
        trips the stop) and is not folded into the estimate.

        Args:
            timestamp: the reading's controller time, s.
            wrench: ``actual_TCP_force``.

        Returns:
            The wrench to judge against the P-stop loads.
        """
        tau = self.config.pstop_load_time_constant_s
        if tau == 0 or not np.all(np.isfinite(wrench)):
            return wrench
        if self._load_estimate_t is not None and timestamp < self._load_estimate_t:
            self._load_estimate_t = None  # the controller's clock restarted: start again
        if self._load_estimate_t is None or timestamp > self._load_estimate_t:
            dt = (
                self.control_period_s
                if self._load_estimate_t is None
                else timestamp - self._load_estimate_t
            )
            self._force_estimate = lag_step(self._force_estimate, wrench[:3], lag_blend(tau, dt))
            self._load_estimate_t = timestamp
        return np.concatenate([self._force_estimate, wrench[3:]])

    def _watch_loads(self, wrench: np.ndarray) -> bool:
        """Software P-stop: trigger the controller's protective stop beyond the P-stop loads.

        Args:
            wrench: the load to judge (:meth:`_follow_load`).
        """
        force = math.sqrt(float(wrench[0] ** 2 + wrench[1] ** 2 + wrench[2] ** 2))
        torque = math.sqrt(float(wrench[3] ** 2 + wrench[4] ** 2 + wrench[5] ** 2))
        if force <= self.pstop_limits.force_n and torque <= self.pstop_limits.torque_nm:
            self._over_limit_since = None
            return False
        now = time.monotonic()
        if self._over_limit_since is None:
            self._over_limit_since = now
        if now - self._over_limit_since < self.config.pstop_debounce_s:
            return False
        _log.warning("load %.1f N / %.2f Nm over the P-stop limits: protective stop", force, torque)
        self._software_pstop = True
        try:
            self._control.triggerProtectiveStop()
        except RuntimeError as exc:
            self._stop_after_failure()
            raise ConnectionLostError(f"triggering the protective stop failed: {exc}") from exc
        return True

    def _is_pstopped(self) -> bool:
        if self._software_pstop:
            return True
        try:
            return bool(self._receive.isProtectiveStopped())
        except RuntimeError as exc:
            raise ConnectionLostError(f"reading the safety state failed: {exc}") from exc

    def _recover(self) -> None:
        """UR's protective-stop recovery: wait, unlock on the dashboard, restart the script.

        Raises:
            ConnectionLostError: the unlock or the restart did not succeed in time.
        """
        seen = self._pstop_seen_at if self._pstop_seen_at is not None else time.monotonic()
        remaining = self.config.pstop_unlock_wait_s - (time.monotonic() - seen)
        if remaining > 0:
            _log.info("protective stop: waiting %.1f s before unlocking (UR's rule)", remaining)
            time.sleep(remaining)
        deadline = time.monotonic() + self.config.pstop_recovery_timeout_s
        self._unlock(deadline)
        while self._receive.isProtectiveStopped():
            if time.monotonic() > deadline:
                raise ConnectionLostError("the protective stop did not clear after the unlock")
            time.sleep(_POLL_S)
        self._software_pstop = False
        self._pstop_seen_at = None
        self._restart_script(deadline)

    def _unlock(self, deadline: float) -> None:
        while True:
            try:
                if not self._dashboard.isConnected():
                    self._dashboard.connect()
                self._dashboard.closeSafetyPopup()
                self._dashboard.unlockProtectiveStop()
                return
            except RuntimeError as exc:  # refused ("Cannot unlock ... until 5s") or link lost
                if time.monotonic() > deadline:
                    raise ConnectionLostError(
                        f"unlocking the protective stop failed: {exc}"
                    ) from exc
                _log.info("unlock refused (%s); retrying", exc)
                time.sleep(_UNLOCK_RETRY_S)

    def _restart_script(self, deadline: float) -> None:
        """Re-upload the control script (the stop aborted it) and set the TCP and payload again."""
        control = self._control
        try:
            if not control.isProgramRunning():
                if not control.reuploadScript():
                    raise ConnectionLostError("the controller refused the control script")
                while not control.isProgramRunning():  # reuploadScript does not wait
                    if time.monotonic() > deadline:
                        raise ConnectionLostError("the control script did not start")
                    time.sleep(_POLL_S)
            self._apply_tool_settings()
        except (RuntimeError, BackendError) as exc:
            if isinstance(exc, ConnectionLostError):
                raise
            raise ConnectionLostError(f"restarting the control script failed: {exc}") from exc

    def _move_linear(
        self,
        target: np.ndarray,
        speed_m_s: float,
        watch_loads: bool = True,
        stop_force_n: float | None = None,
    ) -> None:
        """moveL to ``target`` asynchronously, polling every 2 ms so Ctrl-C stops it at once.

        Args:
            target: 4x4 tip pose (checked against the workspace first).
            speed_m_s: tool speed, at most ``max_tip_speed_m_s``.
            watch_loads: apply the software P-stop during the move.
            stop_force_n: a guarded move: stop (stopL) and return, at rest, where the tool's
                force has read at least this in ``GUARD_CONTACT_READINGS`` RTDE samples in a
                row (``base.py``).

        Raises:
            SafetyViolationError: the target is outside the workspace or the speed too high.
            BackendError: refused, protective-stopped during the move, not there in time, or
                (guarded) not at rest in time after the stop.
            ConnectionLostError: the link is gone, or the guarded move's stopL failed.
        """
        check_pose_valid(target)
        check_workspace(target[:3, 3], self.safety)
        if speed_m_s > self.config.max_tip_speed_m_s:
            raise SafetyViolationError(f"moveL speed {speed_m_s} m/s exceeds max_tip_speed_m_s")
        start = self._actual_pose()
        acc = self.config.move_acceleration_m_s2
        distance = float(np.linalg.norm(target[:3, 3] - start[:3, 3]))
        deadline = time.monotonic() + distance / speed_m_s + speed_m_s / acc + _MOVE_MARGIN_S
        self._call(
            self._control.moveL, "moveL", pose_to_xyz_rotvec(target).tolist(), speed_m_s, acc, True
        )
        touching, last_sample_s = 0, None
        try:
            while True:
                obs = self._observe(watch_loads)
                if obs.pstop:
                    raise BackendError("protective stop during a moveL")
                if stop_force_n is not None and obs.t_s != last_sample_s:
                    last_sample_s = obs.t_s  # count RTDE samples, not polls
                    loaded = float(np.linalg.norm(obs.wrench[:3])) >= stop_force_n
                    touching = touching + 1 if loaded else 0
                    if touching >= GUARD_CONTACT_READINGS:
                        self._stop_guarded_move(deadline, watch_loads)
                        return
                done = self._control.getAsyncOperationProgress() < 0
                if done and _arrived(obs.pose, target):
                    return
                if time.monotonic() > deadline:
                    raise BackendError(
                        f"moveL did not reach {np.round(target[:3, 3], 4).tolist()} in time"
                    )
                time.sleep(_POLL_S)
        except BaseException:
            self._stop_move()
            raise

    def _stop_guarded_move(self, deadline: float, watch_loads: bool) -> None:
        """A guarded move has touched: stopL, then wait until the controller's own target speed
        is zero (the arm at rest where it touched).

        Raises:
            ConnectionLostError: stopL failed (unlike :meth:`_stop_move`, not just logged: the
                moveL would carry on into what it touched).
            BackendError: a protective stop, or not at rest by ``deadline``.
        """
        try:
            self._control.stopL(self.config.move_acceleration_m_s2)
        except RuntimeError as exc:
            self._stop_after_failure()
            raise ConnectionLostError(
                f"stopL after the guarded move touched failed: {exc}"
            ) from exc
        while True:
            if self._observe(watch_loads).pstop:
                raise BackendError("protective stop during a moveL")
            try:
                speed = float(np.linalg.norm(self._receive.getTargetTCPSpeed()[:3]))
            except RuntimeError as exc:
                self._stop_after_failure()
                raise ConnectionLostError(f"reading the tool speed failed: {exc}") from exc
            if speed < _STILL_M_S:
                return
            if time.monotonic() > deadline:
                raise BackendError("the arm did not come to rest after stopL")
            time.sleep(_POLL_S)

    def _stop_move(self) -> None:
        try:
            if self._control is not None:
                self._control.stopL(self.config.move_acceleration_m_s2)
        except RuntimeError as exc:
            _log.warning("stopL failed: %s", exc)

    def _stop_after_failure(self) -> None:
        """Best effort to stop the arm before reporting a failure (never raises)."""
        if self._control is None:
            return
        try:
            self._control.servoStop(self.config.stop_deceleration_m_s2)
        except Exception as exc:  # noqa: BLE001 - the failure being reported matters more
            _log.warning("servoStop after a failure did not succeed: %s", exc)


def _arrived(pose: np.ndarray, target: np.ndarray) -> bool:
    if float(np.linalg.norm(pose[:3, 3] - target[:3, 3])) > _ARRIVED_M:
        return False
    return float(np.linalg.norm(so3_log(pose[:3, :3] @ target[:3, :3].T))) <= _ARRIVED_RAD


def _disconnect_dashboard(client: Any) -> None:  # noqa: ANN401
    if client.isConnected():
        client.disconnect()


def _close(name: str, client: Any, close: Callable[[Any], None]) -> None:  # noqa: ANN401
    if client is None:
        return
    try:
        close(client)
    except Exception as exc:  # noqa: BLE001 - closing the others matters more
        _log.warning("closing the %s client failed: %s", name, exc)
