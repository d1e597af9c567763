"""The ``excavate`` command line (Typer). Thin: load the config, call the runner, report or tune.

Every command that reads a config prints each problem with its YAML path and line and exits with
code 2, never a traceback.
"""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from excavate.config.loader import (
    ConfigError,
    LoadedExperiment,
    load_experiment,
    select_conditions,
)

app = typer.Typer(
    help="Experiment runner for autonomous robotic excavation (PDS, swivel/twist/dive, RAIC).\n\n"
    "Example: excavate run configs/quickstart.yaml",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
tune_app = typer.Typer(
    help="Find controller gains, RAIC limits and primitive parameters.", no_args_is_help=True
)
app.add_typer(tune_app, name="tune")

console = Console()
err_console = Console(stderr=True, soft_wrap=True)  # messages stay whole lines, for logs and tests

EXIT_BAD_INPUT = 2
EXIT_NOT_AVAILABLE = 3

SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a field, e.g. --set scoop.depth_m=0.06 (repeatable)."),
]


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, a batch scheduler, ``docker stop``), raised where Ctrl-C raises
    ``KeyboardInterrupt``, so that both end a command the same way: the backend disconnected in a
    ``finally`` (on the UR5e, the arm stopped), the records kept, the run marked ``interrupted``.
    Without it Python dies at once on SIGTERM and no ``finally`` runs."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated()


@app.callback()
def _every_command() -> None:
    signal.signal(signal.SIGTERM, _raise_terminated)


def _interrupted_exit_code(exc: KeyboardInterrupt) -> int:
    """The shell's convention, 128 + the signal: 143 for SIGTERM, 130 for Ctrl-C."""
    return 128 + (signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)


def _fail(message: str, code: int = EXIT_BAD_INPUT) -> typer.Exit:
    err_console.print(f"[bold red]error:[/] {message}", highlight=False)
    return typer.Exit(code)


def _load(path: Path, sets: list[str] | None, only: list[str] | None = None) -> LoadedExperiment:
    try:
        return select_conditions(load_experiment(path, sets or []), only or [])
    except ConfigError as exc:
        _print_problems(path, exc)
        raise typer.Exit(EXIT_BAD_INPUT) from None


def _print_problems(path: Path, exc: ConfigError) -> None:
    err_console.print(f"[bold red]{path}[/]: {len(exc.problems)} problem(s)", highlight=False)
    for p in exc.problems:
        err_console.print(f"  {p}", highlight=False, markup=False)


# --------------------------------------------------------------------------- validate / schema


@app.command()
def validate(
    files: Annotated[list[Path], typer.Argument(help="Experiment files to check.")],
    set_: SetOption = None,
) -> None:
    """Check experiment files and print every problem with its YAML path and line.

    Example: excavate validate configs/*.yaml
    """
    bad = 0
    for f in files:
        try:
            loaded = load_experiment(f, set_ or [])
        except ConfigError as exc:
            _print_problems(f, exc)
            bad += 1
            continue
        e = loaded.experiment
        console.print(
            f"[green]ok[/] {f}: {e.name}, {len(e.conditions)} condition(s) x {e.trials} trial(s), backend {e.backend.type}",
            highlight=False,
        )
    if bad:
        raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
def schema() -> None:
    """Print the JSON Schema of experiment files (for editor completion and checking).

    Example: excavate schema > excavate.schema.json
    """
    from excavate.config.experiment import Experiment

    s = Experiment.model_json_schema()
    s["properties"]["grid"] = {
        "type": "object",
        "description": "A sweep: dotted field names mapped to lists of values; one condition per point.",
        "additionalProperties": {"type": "array"},
    }
    s["properties"]["include"] = {
        "description": "Config fragments merged under this file (this file wins).",
        "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}],
    }
    sys.stdout.write(json.dumps(s, indent=2) + "\n")


# --------------------------------------------------------------------------- plan


@app.command()
def plan(
    file: Annotated[Path, typer.Argument(help="Experiment file.")],
    out: Annotated[Path, typer.Option("--out", help="CSV of the planned tip trajectory.")] = Path(
        "plan.csv"
    ),
    condition: Annotated[
        str | None, typer.Option(help="Condition to plan (default: the first).")
    ] = None,
    plot: Annotated[Path | None, typer.Option(help="Figure of the plan (PNG or PDF).")] = None,
    trial: Annotated[int, typer.Option(help="Trial whose start point is used.")] = 0,
    set_: SetOption = None,
) -> None:
    """Write the planned tip trajectory of one condition as CSV (and a figure).

    Example: excavate plan configs/slate_ablation.yaml --condition raic_primitives --out plan.csv --plot plan.png
    """
    from excavate.runner import plan_for, scoop_tasks
    from excavate.trajectory.export import plot_plan, write_plan_csv

    loaded = _load(file, set_)
    e = loaded.experiment
    try:
        c = e.condition(condition) if condition else e.conditions[0]
    except KeyError as exc:
        raise _fail(str(exc.args[0])) from None
    tasks = [t for t in scoop_tasks(e) if t.condition == c.name]
    if not 0 <= trial < len(tasks):
        raise _fail(f"--trial must be in 0..{len(tasks) - 1}")
    traj = plan_for(c, tasks[trial], 0.002)
    try:
        write_plan_csv(traj, out)
        if plot is not None:
            plot_plan(traj, plot, title=f"{e.name}: {c.name}")
    except OSError as exc:
        raise _fail(f"cannot write {exc.filename}: {exc.strerror}") from None
    phases = ", ".join(f"{k} {v:.2f} s" for k, v in traj.phase_start_s.items())
    console.print(
        f"[green]planned[/] {c.name}: {len(traj.t_s)} samples ({phases}) -> {out}", highlight=False
    )


# --------------------------------------------------------------------------- run


@app.command()
def run(
    file: Annotated[
        Path | None, typer.Argument(help="Experiment file (optional with --resume).")
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="Run folder (default runs/<name>/<time>).")
    ] = None,
    resume: Annotated[
        Path | None, typer.Option("--resume", help="Continue this run folder.")
    ] = None,
    force: Annotated[
        bool, typer.Option(help="Resume even if the config or code changed (recorded).")
    ] = False,
    workers: Annotated[
        int, typer.Option(min=1, max=64, help="Parallel processes (or Ray CPUs).")
    ] = 1,
    executor: Annotated[
        str, typer.Option(help="local (processes on this machine) or ray.")
    ] = "local",
    address: Annotated[
        str | None, typer.Option(help="Ray cluster address (with --executor ray).")
    ] = None,
    gui: Annotated[bool, typer.Option(help="Open the PyBullet viewer (simulator only).")] = False,
    yes: Annotated[
        bool, typer.Option("--yes", help="Operator confirmation to move a real arm.")
    ] = False,
    set_: SetOption = None,
    only: Annotated[
        list[str] | None,
        typer.Option(
            "--only",
            help="Run only the conditions whose names match, e.g. --only '*.gravel' "
            "(shell wildcards, repeatable).",
        ),
    ] = None,
) -> None:
    """Carry out every condition x trial of an experiment and record each scoop.

    Example: excavate run configs/quickstart.yaml --workers 2
    """
    from excavate.progress import RunProgress
    from excavate.runner import RunError, default_run_dir, run_experiment

    if file is None and resume is None:
        raise _fail("give an experiment file, or --resume RUN_DIR")
    if file is None:
        assert resume is not None
        file = resume / "config.yaml"
        if not file.is_file():
            raise _fail(f"{resume} has no config.yaml: is it a run folder?")
    sets = list(set_ or [])
    if gui:
        sets.append("backend.gui=true")
    selected = _load(file, sets, only)  # the conditions to run (--only checked against the file)
    # A resume keeps the folder's whole experiment, so each condition keeps its index (and its
    # records' condition_index); --only then picks which conditions' scoops run.
    loaded = _load(file, sets) if resume is not None and only else selected
    e = selected.experiment
    if e.backend.type == "ur5e":
        from excavate.backends.ur5e.preview import confirm_run

        refusal = confirm_run(e, e.backend, yes, console)
        if refusal is not None:
            raise _fail(refusal)
        # Ctrl-C must stop the arm however the run was started. A shell starts background jobs
        # (`cmd &`, nohup) with SIGINT ignored, and Python then leaves it ignored: SIGINT did nothing.
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if workers > 1 and gui:
        raise _fail("--gui needs --workers 1")
    if executor not in ("local", "ray"):
        raise _fail(f"--executor must be local or ray, got {executor!r}")
    if e.backend.type == "ur5e" and (workers > 1 or executor != "local"):
        raise _fail("a real arm runs one scoop at a time: use --workers 1 and the local executor")
    run_dir = resume if resume is not None else (out or default_run_dir(e))
    if out is not None and resume is not None and out != resume:
        raise _fail("give either --out or --resume, not both")
    progress = RunProgress(console, e)
    try:
        outcome = run_experiment(
            loaded,
            run_dir,
            workers=workers,
            executor=executor,
            address=address,
            resume=resume is not None,
            force=force,
            progress=progress,
            argv=sys.argv,
            only=only if resume is not None else None,
        )
    except RunError as exc:
        raise _fail(str(exc)) from None
    except NotImplementedError as exc:
        raise _fail(str(exc), EXIT_NOT_AVAILABLE) from None
    except KeyboardInterrupt as exc:
        err_console.print(
            f"[yellow]interrupted[/]: records so far are kept; continue with: excavate run --resume {run_dir}"
        )
        raise typer.Exit(_interrupted_exit_code(exc)) from None
    progress.print_summary(outcome)
    if outcome.stopped_by:
        err_console.print(
            f"[bold red]the run stopped[/]: {outcome.stopped_by}. Records so far are kept; after checking the robot, "
            f"continue with: excavate run --resume {run_dir}",
            highlight=False,
        )
        raise typer.Exit(1)


# --------------------------------------------------------------------------- bench


@app.command()
def bench(
    terrain: Annotated[
        list[str] | None,
        typer.Option(
            "--terrain",
            metavar="NAME",
            help="Terrain preset to measure (repeatable; default: all).",
        ),
    ] = None,
    json_out: Annotated[
        Path | None, typer.Option("--json", metavar="FILE", help="Write every figure as JSON.")
    ] = None,
    quick: Annotated[
        bool, typer.Option("--quick", help="Two seeds and fewer scoops (a few minutes).")
    ] = False,
    workers: Annotated[
        int, typer.Option(min=1, max=64, help="Workers of the projected paper ablation run.")
    ] = 2,
) -> None:
    """Simulator speed per terrain side by side with the slow and PyBullet-default settings, the
    physics check, the control step, 1 vs 2 workers and the projected paper ablation wall time.

    Example: excavate bench --terrain gravel --terrain slate --json bench.json --quick
    """
    from excavate.bench import BENCH_TERRAINS, BenchOptions, render, run_bench
    from excavate.config.terrain import preset_names

    names = tuple(terrain or BENCH_TERRAINS)
    unknown = sorted(set(names) - set(preset_names()))
    if unknown:
        raise _fail(f"unknown terrain {', '.join(unknown)}; known: {', '.join(preset_names())}")
    options = (BenchOptions.quick if quick else BenchOptions)(terrains=names, workers=workers)
    result = run_bench(options, log=lambda message: err_console.print(message, highlight=False))
    console.print(render(result))
    if json_out is not None:
        json_out.write_text(json.dumps(result, indent=2) + "\n")
        err_console.print(f"wrote {json_out}", highlight=False)


# --------------------------------------------------------------------------- report and tune


@app.command()
def report(
    run_dirs: Annotated[
        list[Path], typer.Argument(help="Run folders to report (merged into one table).")
    ],
    fmt: Annotated[str, typer.Option("--format", help="table, md, latex, csv or json.")] = "table",
    out: Annotated[
        Path | None, typer.Option("--out", help="Folder for the table file and the figures.")
    ] = None,
    baseline: Annotated[
        str | None, typer.Option(help="Method the p-values compare against (default: the first).")
    ] = None,
    figures: Annotated[bool, typer.Option(help="Write the figures (PNG and PDF).")] = True,
    scoop: Annotated[
        list[str] | None,
        typer.Option(
            "--scoop", help="Scoop for the trace and strobe figures: condition/trial (repeatable)."
        ),
    ] = None,
    volume_method: Annotated[
        str, typer.Option(help="Volume measure of the table: held_bulk or heightmap.")
    ] = "held_bulk",
    error_bars: Annotated[
        str, typer.Option(help="Error bars of the sweep figure: std or ci.")
    ] = "std",
    reference: Annotated[
        Path | None,
        typer.Option(
            "--reference",
            metavar="FILE",
            help="Reference table to set beside the results, with rank correlations and the bar "
            "(configs/reference/paper_table.yaml).",
        ),
    ] = None,
) -> None:
    """The paper's ablation table (mean ± std, 95% CI, p-values against a baseline) and figures.

    Example: excavate report runs/slate_ablation/2026-12-13_21-00-00 --format md --out report/

    Against the paper: add --reference configs/reference/paper_table.yaml
    """
    from excavate.report import ReportError, build_report

    try:
        build_report(
            run_dirs,
            fmt=fmt,
            out_dir=out,
            baseline=baseline,
            figures=figures,
            scoops_for_traces=scoop,
            console=console,
            volume_method=volume_method,
            error_bars=error_bars,
            reference=reference,
        )
    except ReportError as exc:
        raise _fail(str(exc)) from None


@tune_app.command("gains")
def tune_gains(
    file: Annotated[Path, typer.Argument(help="Experiment file.")],
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Tuning folder (default runs/tune/gains/<name>/<time>)."),
    ] = None,
    max_trials: Annotated[
        int, typer.Option("--max-trials", min=1, max=100, help="Most trials per stage.")
    ] = 12,
    fragment: Annotated[
        Path | None,
        typer.Option(help="Where the controller fragment goes (default <out>/gains.yaml)."),
    ] = None,
    scoops: Annotated[int, typer.Option(min=1, max=100, help="Scoops per trial.")] = 2,
    terrain: Annotated[
        str | None, typer.Option(help="Terrain preset to tune on (default: a pilot picks).")
    ] = None,
    k_start: Annotated[float, typer.Option(min=1.0, help="First linear stiffness (N/m).")] = 100.0,
    k_factor: Annotated[float, typer.Option(min=1.01, help="Stiffness schedule ratio.")] = 1.25,
    b_start: Annotated[float, typer.Option(min=0.1, help="First linear damping (Ns/m).")] = 10.0,
    b_factor: Annotated[float, typer.Option(min=1.01, help="Damping schedule ratio.")] = 1.5,
    max_reversals: Annotated[
        int, typer.Option(min=0, help="Most tracking-error reversals after contact.")
    ] = 1,
    yes: Annotated[
        bool, typer.Option("--yes", help="Operator confirmation to move a real arm.")
    ] = False,
    set_: SetOption = None,
) -> None:
    """Raise stiffness until PDS penetrates, then damping until oscillation is small.

    Stiffness (linear:rotational = 750:80) rises on a geometric schedule until every scoop reaches
    90% of the planned depth without a P-stop; then damping (330:12) rises until the tracking error
    after first contact reverses at most --max-reversals times (docs/tune.md).

    Example: excavate tune gains configs/slate_ablation.yaml --out runs/tune/slate_gains
    """
    from excavate.tune.common import TrialRunner, TuneError, TuneProgress, stamp
    from excavate.tune.gains import GainSettings, failure_message
    from excavate.tune.gains import tune_gains as run_tuner
    from excavate.tune.tables import gains_table, pilot_table

    loaded = _load(file, set_)
    if loaded.experiment.backend.type == "ur5e" and not yes:
        raise _fail(
            "this config moves a real UR5e in every tuning trial; nothing moves without operator "
            "confirmation: add --yes once the workspace is clear (see docs/hardware.md)"
        )
    out_dir = out or Path("runs") / "tune" / "gains" / loaded.experiment.name / stamp()
    settings = GainSettings(
        scoops=scoops,
        max_trials=max_trials,
        k_start_n_m=k_start,
        k_factor=k_factor,
        b_start_ns_m=b_start,
        b_factor=b_factor,
        max_reversals=max_reversals,
        terrain=terrain,
    )
    try:
        with TuneProgress(console, None) as bars:
            result = run_tuner(
                loaded, out_dir, settings, TrialRunner(progress=bars, argv=sys.argv), fragment
            )
    except TuneError as exc:
        raise _fail(str(exc), exc.code) from None
    except KeyboardInterrupt as exc:
        err_console.print(f"[yellow]interrupted[/]: the trials so far are in {out_dir}")
        raise typer.Exit(_interrupted_exit_code(exc)) from None
    if result.pilot:
        console.print(pilot_table(result.pilot))
    console.print(gains_table(result))
    if result.fragment is None:
        raise _fail(failure_message(result, settings), 1)
    console.print(
        f"[green]gains[/] {result.controller} -> {result.fragment} (evidence: {out_dir})",
        highlight=False,
    )


@tune_app.command("limits")
def tune_limits(
    f_max_n: Annotated[
        float | None, typer.Option(help="P-stop force, N (default 60, the paper's).")
    ] = None,
    t_max_nm: Annotated[
        float | None, typer.Option(help="P-stop torque, Nm (default 10, the paper's).")
    ] = None,
    from_hardware: Annotated[
        bool,
        typer.Option(
            "--from-hardware", help="Measure F_max/T_max: push the tip until the arm P-stops."
        ),
    ] = False,
    host: Annotated[
        str | None, typer.Option(help="UR controller address (--from-hardware).")
    ] = None,
    yes: Annotated[
        bool, typer.Option("--yes", help="Operator confirmation: ready to push the arm.")
    ] = False,
    timeout_s: Annotated[
        float, typer.Option(min=1.0, max=600.0, help="Give up without a P-stop after this long.")
    ] = 60.0,
    fragment: Annotated[Path, typer.Option(help="Where the RAIC fragment goes.")] = Path(
        "raic.yaml"
    ),
    force: Annotated[bool, typer.Option(help="Overwrite an existing --fragment.")] = False,
) -> None:
    """RAIC cut-offs and scales from the P-stop loads (the paper's rule).

    c = 25% of max, s = 1/(50% of max), c_fb = 0, s_fb = 1/(25% of max), from F_max on the force
    axes and T_max on the torque axes. With --from-hardware the peak |force| and |torque| read at
    500 Hz until the protective stop are F_max and T_max.

    Example: excavate tune limits --f-max-n 60 --t-max-nm 10 --fragment raic.yaml

    Example: excavate tune limits --from-hardware --host 192.168.1.10 --yes
    """
    from excavate.tune.common import TuneError, write_fragment
    from excavate.tune.limits import limits_fragment, limits_table, record_push

    if fragment.exists() and not force:
        raise _fail(f"{fragment} exists: add --force to overwrite it, or choose another --fragment")
    if from_hardware:
        if f_max_n is not None or t_max_nm is not None:
            raise _fail("give either --from-hardware or --f-max-n/--t-max-nm, not both")
        if not host:
            raise _fail("--from-hardware needs --host (the UR controller's address)")
        if not yes:
            raise _fail(
                "--from-hardware ends in a protective stop of a real arm: add --yes once an operator "
                "stands ready to push the scoop's tip (docs/tune.md)"
            )
    try:
        if from_hardware:
            assert host is not None
            console.print(
                f"Reading the wrench of {host} at 500 Hz. Push the scoop's tip firmly until the "
                f"arm protective-stops (timeout {timeout_s:g} s).",
                highlight=False,
            )
            push = record_push(host, timeout_s=timeout_s)
            f_max, t_max = push.peak_force_n, push.peak_torque_nm
            source = f"measured on {host}: {push.samples} readings over {push.duration_s:.1f} s"
        else:
            f_max = 60.0 if f_max_n is None else f_max_n
            t_max = 10.0 if t_max_nm is None else t_max_nm
            source = "given"
        data = limits_fragment(f_max, t_max)
        console.print(limits_table(data["controller"], source))
        write_fragment(
            fragment,
            data,
            [
                f"excavate tune limits: F_max = {f_max:.4g} N, T_max = {t_max:.4g} Nm ({source})",
                "RAIC: c = 25% of max, s = 1/(50% of max), c_fb = 0, s_fb = 1/(25% of max)",
                "include it from an experiment file: include: [raic.yaml]",
            ],
        )
    except TuneError as exc:
        raise _fail(str(exc), exc.code) from None
    console.print(f"[green]wrote[/] {fragment}", highlight=False)


@tune_app.command("primitives")
def tune_primitives(
    file: Annotated[Path, typer.Argument(help="Experiment file.")],
    terrain: Annotated[str, typer.Option(help="Terrain preset to search on.")],
    budget: Annotated[
        int, typer.Option(min=1, max=10000, help="Finished trials wanted in the study in all.")
    ],
    max_pstop_rate: Annotated[
        float, typer.Option(min=0.0, max=1.0, help="Largest feasible P-stop rate.")
    ] = 0.25,
    trials_per_point: Annotated[
        int, typer.Option(min=1, max=1000, help="Scoops per trial (paper: 6).")
    ] = 3,
    study_dir: Annotated[
        Path | None,
        typer.Option(help="Study folder (default runs/tune/primitives/<name>_<terrain>)."),
    ] = None,
    resume: Annotated[bool, typer.Option(help="Continue the study in --study-dir.")] = False,
    condition: Annotated[
        str | None,
        typer.Option(help="Condition whose setup is searched (default: the first on --terrain)."),
    ] = None,
    seed: Annotated[int, typer.Option(min=0, help="Sampler seed.")] = 0,
    space: Annotated[
        list[str] | None,
        typer.Option(
            "--space", help="Narrow a range: NAME=LOW:HIGH, e.g. swivel_frequency_hz=0.25:2."
        ),
    ] = None,
    fragment: Annotated[
        Path | None,
        typer.Option(
            help="Where the primitives fragment goes (default <study-dir>/primitives.yaml)."
        ),
    ] = None,
    yes: Annotated[
        bool, typer.Option("--yes", help="Operator confirmation to move a real arm.")
    ] = False,
    set_: SetOption = None,
) -> None:
    """Search primitive parameters that maximise volume under a P-stop bound.

    Optuna's TPE (seeded) proposes A_swivel, f_swivel, A_twist, f_twist and s within the config's
    field limits; every trial is a run folder; the study is an SQLite file, so --resume continues
    it and runs only budget - finished new trials (docs/tune.md).

    Example: excavate tune primitives configs/gravel_ablation.yaml --terrain gravel --budget 40

    Example: excavate tune primitives configs/gravel_ablation.yaml --terrain gravel --budget 60 --resume
    """
    from excavate.tune.common import TrialRunner, TuneError, TuneProgress, condition_for_terrain
    from excavate.tune.primitives import SearchSettings, parse_space, search_space
    from excavate.tune.primitives import tune_primitives as run_search
    from excavate.tune.tables import search_table

    loaded = _load(file, set_)
    if loaded.experiment.backend.type == "ur5e" and not yes:
        raise _fail(
            "this config moves a real UR5e in every tuning trial; nothing moves without operator "
            "confirmation: add --yes once the workspace is clear (see docs/hardware.md)"
        )
    name = loaded.experiment.name
    folder = study_dir or Path("runs") / "tune" / "primitives" / f"{name}_{terrain}"
    try:
        dims = search_space(parse_space(space or []))
        chosen = condition_for_terrain(loaded, terrain, condition)
        settings = SearchSettings(
            budget=budget,
            max_pstop_rate=max_pstop_rate,
            trials_per_point=trials_per_point,
            seed=seed,
            space=dims,
        )
        with TuneProgress(console, budget) as bars:
            result = run_search(
                loaded,
                chosen,
                folder,
                settings,
                TrialRunner(progress=bars, argv=sys.argv),
                resume=resume,
                fragment=fragment,
            )
    except TuneError as exc:
        raise _fail(str(exc), exc.code) from None
    except KeyboardInterrupt as exc:
        err_console.print(
            f"[yellow]interrupted[/]: the study is kept; continue with --resume --study-dir {folder}"
        )
        raise typer.Exit(_interrupted_exit_code(exc)) from None
    console.print(search_table(result.rows, result.best, [d.name for d in dims]))
    note = f"{result.ran} new trial(s)" + (
        f", {result.requeued} interrupted one(s) requeued" if result.requeued else ""
    )
    if result.fragment is None:
        raise _fail(
            f"no trial met the P-stop bound {max_pstop_rate:.0%} ({note}); raise --budget and "
            f"--resume, or relax --max-pstop-rate",
            1,
        )
    console.print(f"[green]best[/] -> {result.fragment} ({note}; study: {folder})", highlight=False)


@app.command("virtual-ur5e")
def virtual_ur5e(
    host: Annotated[
        str, typer.Option(help="Loopback address to listen on (ports 29999, 30003, 30004).")
    ] = "127.0.0.1",
    unlock_delay_s: Annotated[
        float, typer.Option(help="UR's wait before a protective stop may be unlocked.")
    ] = 5.0,
) -> None:
    """Start a virtual UR5e controller (a test double and rehearsal tool, not a real arm).

    Example: excavate virtual-ur5e --host 127.0.0.1
    """
    from excavate.backends.virtual_ur5e import serve

    try:
        serve(host, unlock_delay_s=unlock_delay_s)
    except OSError as exc:
        raise _fail(f"cannot listen on {host}: {exc.strerror}") from None


def main() -> None:
    """Entry point for ``python -m excavate``."""
    app()
