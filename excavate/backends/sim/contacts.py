"""Where on the scoop the bed pushes: the contact normal forces summed per part of the scoop.

The wrist reading (``sensing.py``) is the sum over every contact; this splits it by where the
contacts sit in the scoop's frame (``scoop.py``: x heel to tip, y across the edge, z out of the
bowl): the cutting edge, the bottom plate's underside and inside, the side walls, the back wall
(the heel) and the handle. Only normal forces are summed: PyBullet reports a contact's friction
directions in its internal manifold's orientation, whose sign the caller cannot know.

A diagnostic, not part of a run: it replays one scoop of a config and prints the parts' loads at
the scoop's peak load (or at its P-stop) and on average, and how the wrist's reading of the
instant (what the protective stop's estimate follows, ``safety.py``) varies from one period to the
next beside the sensor's band-limited reading::

    python -m excavate.backends.sim.contacts configs/gravel_ablation.yaml --condition 3 --trial 0
    python -m excavate.backends.sim.contacts configs/paper_ablation.yaml --condition 7 --trial 9 \
        --set seed=100 --set backend.pstop_load_time_constant_s=0

``--series loads.csv`` also writes the loads period by period (``write_series``), to follow a part's
load through the primitives' cycles (docs/fidelity.md, session 18).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
import pybullet as p

from excavate.backends.sim.scoop import ScoopGeometry

PARTS = ("edge", "bottom_under", "bottom_inside", "side", "back", "handle")
#: Contacts this close behind the tip (and within a centimetre of the bottom plate) are the edge's.
EDGE_DEPTH_M = 0.008


def scoop_part(local: np.ndarray, geometry: ScoopGeometry) -> str:
    """The part of the scoop a contact point belongs to.

    Args:
        local: the point in the scoop (tip) frame (m).
        geometry: the scoop's dimensions.

    Returns:
        One of :data:`PARTS`.
    """
    x, y, z = (float(v) for v in local)
    slack = 2 * geometry.thickness_m
    if x > -EDGE_DEPTH_M and abs(z) < 0.01:
        return "edge"
    if z > geometry.wall_height_m + slack:
        return "handle"
    if x < -geometry.length_m + slack:
        return "back"
    if abs(y) > geometry.width_m / 2 - slack:
        return "side"
    # The bottom plate spans z in [-thickness, 0]: grains resting inside touch it at z ~ 0.
    return "bottom_under" if z < -geometry.thickness_m / 2 else "bottom_inside"


def loads_by_part(
    client: int, arm: int, link: int, tip_pose: np.ndarray, geometry: ScoopGeometry
) -> dict[str, np.ndarray]:
    """The normal forces of every contact on the scoop (grains, box, obstacles), summed per part
    (world frame, N).

    Args:
        client: PyBullet physics client id.
        arm: body id of the arm.
        link: the scoop's link index.
        tip_pose: 4x4 world pose of the scoop (tip) frame.
        geometry: the scoop's dimensions.

    Returns:
        Part name -> force (3,), every part of :data:`PARTS` present.
    """
    loads = {part: np.zeros(3) for part in PARTS}
    R, tip = tip_pose[:3, :3], tip_pose[:3, 3]
    for contact in p.getContactPoints(bodyA=arm, linkIndexA=link, physicsClientId=client):
        local = R.T @ (np.asarray(contact[5]) - tip)
        # contactNormalOnB points from B towards A (the scoop): the push on the scoop.
        loads[scoop_part(local, geometry)] += contact[9] * np.asarray(contact[7])
    return loads


def main(argv: list[str] | None = None) -> None:
    """Replay one scoop of a config and print where its load sat."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", help="experiment YAML (its backend must be the simulator)")
    parser.add_argument("--condition", type=int, default=0, help="condition index")
    parser.add_argument("--trial", type=int, default=0)
    parser.add_argument(
        "--series",
        type=Path,
        default=None,
        help="also write the scoop's loads per part, period by period, to this CSV",
    )
    parser.add_argument(
        "--set",
        dest="sets",
        action="append",
        default=[],
        help="override a config value, as excavate run's --set (repeatable)",
    )
    args = parser.parse_args(argv)

    from excavate.backends import make_backend
    from excavate.backends.base import Backend, ScoopSetup
    from excavate.backends.sim.backend import SimBackend
    from excavate.config.loader import load_experiment
    from excavate.control.loop import run_scoop
    from excavate.runner import default_cache_dir, plan_for, scoop_tasks

    loaded = load_experiment(args.config, args.sets)
    experiment = loaded.experiment
    condition = experiment.conditions[args.condition]
    task = next(
        t
        for t in scoop_tasks(experiment)
        if t.condition_index == args.condition and t.trial == args.trial
    )
    backend = make_backend(
        experiment.backend,
        loaded.terrains[condition.name],
        condition.limits,
        condition.scoop.surface_z_m,
        default_cache_dir(),
    )
    if not isinstance(backend, SimBackend):
        raise SystemExit("the config's backend is not the simulator")
    samples: list[tuple[float, bool, np.ndarray, dict[str, np.ndarray], np.ndarray]] = []

    def record(sim: SimBackend) -> None:
        observation = sim.read()
        wrist = sim.raw_wrench[:3]
        sensed = observation.wrench[:3]
        samples.append((observation.t_s, observation.pstop, wrist, sim.loads_by_part(), sensed))

    backend.period_hook = record
    backend.connect()
    try:
        trajectory = plan_for(condition, task, Backend.control_period_s)
        setup = ScoopSetup(
            trajectory.poses[0],
            task.seed,
            task.trial,
            condition.name,
            trajectory.region_xy_m(margin_m=0.0),
        )
        result = run_scoop(backend, condition, trajectory, setup)
    finally:
        backend.disconnect()
    # The scoop's own periods: after the last reset of the clock (prepare_scoop sets t = 0).
    clock = [s[0] for s in samples]
    first = max(i for i in range(len(clock)) if i == 0 or clock[i] < clock[i - 1])
    scoop = samples[first:]
    stops = [i for i, s in enumerate(scoop) if s[1]]
    if stops:  # what follows a P-stop is the hold and the withdrawal, not the scoop
        scoop = scoop[: stops[0] + 1]
    if args.series is not None:
        write_series(args.series, scoop)
    total = np.array([np.linalg.norm(sum(s[3].values())) for s in scoop])
    at = stops[0] if stops else int(np.argmax(total))
    window = scoop[max(at - 9, 0) : at + 1]
    label = "P-stop" if stops else "peak load"
    print(f"{condition.name}, trial {task.trial}: P-stop {result.pstop}")
    print(f"at the {label}, t = {scoop[at][0]:.2f} s (20 ms means, world frame, N):")
    wrist = np.mean([s[2] for s in window], axis=0)
    print(f"  {'wrist force':14s} {np.round(wrist, 1).tolist()} (normal and friction)")
    for part in PARTS:
        mean = np.mean([s[3][part] for s in window], axis=0)
        print(f"  {part:14s} {np.round(mean, 1).tolist()}")
    print("mean magnitude per part from the scoop's first second to its end or P-stop (N):")
    late = [s for s in scoop if s[0] >= 1.0]
    for part in PARTS:
        magnitude = np.mean([np.linalg.norm(s[3][part]) for s in late]) if late else 0.0
        print(f"  {part:14s} {magnitude:.1f}")
    if len(late) > 20:
        _print_period_to_period(late)


def write_series(path: Path, samples: list) -> None:
    """Write a scoop's loads period by period: the wrist's force and each part's normal force.

    Args:
        path: the CSV to write (columns ``t_s``, ``wrist_{x,y,z}_n`` and ``<part>_{x,y,z}_n``,
            world frame).
        samples: ``(t_s, pstop, wrist force, {part: normal force}, sensed force)`` per period.
    """
    header = ["t_s", "pstop"] + [f"{name}_{axis}_n" for name in ("wrist", *PARTS) for axis in "xyz"]
    with path.open("w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(header)
        for t_s, pstop, wrist, parts, _ in samples:
            values = np.concatenate([wrist, *(parts[part] for part in PARTS)])
            writer.writerow([f"{t_s:.3f}", int(pstop), *(f"{v:.3f}" for v in values)])


def _print_period_to_period(samples: list) -> None:
    """How |F| of the wrist's reading of the instant and of the sensor's changes per period."""
    print("|F| from one 2 ms period to the next, from the first second on (N):")
    for label, index in (("of the instant", 2), ("sensor", 4)):
        load = np.array([np.linalg.norm(s[index]) for s in samples])
        mean_20ms = np.convolve(load, np.ones(10) / 10, mode="same")
        deviation = (load - mean_20ms)[10:-10]
        alternation = float(np.corrcoef(deviation[:-1], deviation[1:])[0, 1])
        print(
            f"  {label:14s} median {np.median(load):.1f}, change per period (std) "
            f"{np.std(np.diff(load)):.1f}, lag-1 autocorrelation about the 20 ms mean "
            f"{alternation:+.2f}"
        )


if __name__ == "__main__":
    main()
