"""From an experiment file (plus ``--set`` overrides) to a validated :class:`Experiment`.

Every problem is collected with its YAML path and line, so ``excavate validate`` can print all of
them at once: ``conditions[2].controller.stiffness_linear_n_m: must be > 0 (line 41)``.

File layout (``docs/configs.md``)::

    include: [gains.yaml]        # optional fragments merged under this file (this file wins)
    name: ...; seed: ...; trials: ...; backend: {...}
    terrain/scoop/primitives/controller/limits: the base setup
    conditions: [{name: ..., <overrides of the base setup>}, ...]
    grid: {primitives.swivel_amplitude_rad: [0, pi/16, pi/8]}   # a sweep: one condition per point
"""

from __future__ import annotations

import copy
import difflib
import fnmatch
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from excavate.config.experiment import Condition, Experiment, ImpedanceConfig, RAICConfig, Setup
from excavate.config.kinematic import KinematicBackendConfig
from excavate.config.sim import SimBackendConfig
from excavate.config.terrain import PRESET_DIR, TerrainPreset, preset_names
from excavate.config.types import parse_angle_expression
from excavate.config.ur5e import UR5eBackendConfig
from excavate.config.yaml_lines import Path_, YamlError, load_yaml_with_lines

MAX_FILE_BYTES = 2_000_000
MAX_GRID_POINTS = 1000
SETUP_KEYS = tuple(Setup.model_fields)
# Discriminated sections: when an override switches ``type``, keep only the base fields the new
# type also has (``--set backend.type=ur5e`` on a sim config drops the sim-only settings).
TYPED_SECTIONS: dict[str, dict[str, type[BaseModel]]] = {
    "controller": {"impedance": ImpedanceConfig, "raic": RAICConfig},
    "backend": {
        "sim": SimBackendConfig,
        "ur5e": UR5eBackendConfig,
        "kinematic": KinematicBackendConfig,
    },
}


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a config: where (YAML path, line, file) and what."""

    path: str
    message: str
    line: int | None = None
    file: str = ""

    def __str__(self) -> str:
        where = f" (line {self.line})" if self.line is not None else ""
        prefix = f"{self.path}: " if self.path else ""
        return f"{prefix}{self.message}{where}"


class ConfigError(Exception):
    """A config could not be loaded; ``problems`` lists every reason."""

    def __init__(self, problems: list[Problem]) -> None:
        super().__init__("\n".join(str(p) for p in problems))
        self.problems = problems


@dataclass
class LoadedExperiment:
    """A validated experiment, its resolved terrain presets, and where it came from."""

    experiment: Experiment
    terrains: dict[str, TerrainPreset]  # condition name -> resolved terrain
    source: Path | None


# --------------------------------------------------------------------------- public entry points


def load_experiment(path: str | Path, sets: list[str] | None = None) -> LoadedExperiment:
    """Read, merge, expand and validate an experiment file.

    Args:
        path: the YAML file.
        sets: ``--set dotted.key=value`` overrides, values parsed as YAML.

    Returns:
        The validated experiment with every terrain preset resolved.

    Raises:
        ConfigError: with every problem found (path, message, line).
    """
    path = Path(path)
    raw, lines = _read_yaml_file(path)
    raw, lines = _apply_includes(raw, lines, path)
    return validate_raw(raw, lines, sets or [], source=path)


def validate_raw(
    raw: Any, lines: dict[Path_, int], sets: list[str], source: Path | None = None
) -> LoadedExperiment:
    """Validate already-parsed config data (see :func:`load_experiment`)."""
    file = str(source) if source else ""
    if not isinstance(raw, dict):
        raise ConfigError(
            [Problem("", f"the file must be a mapping of fields, got {_kind(raw)}", 1, file)]
        )
    raw = copy.deepcopy(raw)
    problems: list[Problem] = []
    for item in sets:
        try:
            _apply_set(raw, item)
        except ValueError as exc:
            problems.append(Problem("--set", str(exc), None, file))
    if problems:
        raise ConfigError(problems)

    grid_raw = raw.pop("grid", None)
    conditions_raw = raw.pop("conditions", None)
    base = raw

    # 1. The top level on its own (conditions are validated one by one below).
    try:
        top = Experiment.model_validate(base)
    except ValidationError as exc:
        problems += _problems_from(exc, (), lines, file)
        top = None

    # 2. Conditions and grid, each merged over the base setup.
    expanded = _expand(conditions_raw, grid_raw, lines, file, problems)
    base_setup = {k: base[k] for k in SETUP_KEYS if k in base}
    conditions: list[Condition] = []
    for spec in expanded:
        merged = _merge_setup(base_setup, spec.overrides)
        merged.update(name=spec.name, description=spec.description, grid_point=spec.grid_point)
        try:
            condition = Condition.model_validate(merged)
        except ValidationError as exc:
            problems += [
                _locate(p, spec, lines, file)
                for p in _problems_from(exc, (), lines, file, locate=False)
            ]
            continue
        # The swept values as validated (``pi/16`` becomes 0.196...), for reports and figures.
        point = {key: _value_at(condition, key.split(".")) for key in spec.grid_point}
        conditions.append(
            condition.model_copy(update={"grid_point": point}) if point else condition
        )
    names = [c.name for c in conditions]
    for name in sorted({n for n in names if names.count(n) > 1}):
        problems.append(
            Problem(
                "conditions",
                f"condition name {name!r} appears twice",
                lines.get(("conditions",)),
                file,
            )
        )

    if not expanded and top is not None:
        conditions_for_terrain = top.conditions
    else:
        conditions_for_terrain = conditions
    if top is not None:
        problems += _guard_problems(top, conditions_for_terrain, lines, file)

    # 3. Terrain presets (after overrides), once per distinct terrain.
    terrains: dict[str, TerrainPreset] = {}
    cache: dict[str, TerrainPreset | None] = {}
    for c in conditions_for_terrain:
        key = c.terrain.model_dump_json()
        if key not in cache:
            spec = next((s for s in expanded if s.name == c.name), None)
            cache[key] = _resolve_terrain(
                c.terrain.preset, c.terrain.overrides, _terrain_path(spec), lines, file, problems
            )
        resolved = cache[key]
        if resolved is not None:
            terrains[c.name] = resolved

    if problems:
        raise ConfigError(_dedupe(problems))
    assert top is not None
    experiment = top.model_copy(update={"conditions": conditions} if expanded else {})
    return LoadedExperiment(experiment=experiment, terrains=terrains, source=source)


def _guard_problems(
    top: Experiment, conditions: list[Condition], lines: dict, file: str
) -> list[Problem]:
    """A guarded descent must stop on contact below every condition's protective-stop force."""
    stop_force_n = getattr(top.backend, "approach_stop_force_n", None)
    if stop_force_n is None:
        return []
    return [
        Problem(
            "backend.approach_stop_force_n",
            f"must be below the limits.force_n of condition {c.name!r} ({c.limits.force_n} N), "
            f"got {stop_force_n}: the descent would trip the protective stop before it stops on "
            "contact",
            lines.get(("backend", "approach_stop_force_n")),
            file,
        )
        for c in conditions
        if stop_force_n >= c.limits.force_n
    ]


def condition_matches(name: str, patterns: list[str]) -> bool:
    """Whether condition ``name`` matches one of ``patterns`` (shell wildcards, as ``--only``)."""
    return any(fnmatch.fnmatchcase(name, pattern) for pattern in patterns)


def select_conditions(loaded: LoadedExperiment, patterns: list[str]) -> LoadedExperiment:
    """Keep only the conditions whose names match one of ``patterns`` (shell wildcards).

    This is how a long experiment is split into runs that each fit a session or a machine, e.g.
    ``--only '*.gravel'`` on ``configs/paper_ablation.yaml``; ``excavate report A B`` merges them.

    Args:
        loaded: a validated experiment.
        patterns: ``fnmatch`` patterns on condition names; an empty list keeps every condition.

    Returns:
        The experiment with the matching conditions, in their order in the file.

    Raises:
        ConfigError: a pattern matches no condition (the message lists the names there are).
    """
    if not patterns:
        return loaded
    conditions = loaded.experiment.conditions
    file = str(loaded.source) if loaded.source else ""
    problems = [
        Problem(
            "--only",
            f"{pattern!r} matches no condition; the config has: "
            + ", ".join(c.name for c in conditions),
            None,
            file,
        )
        for pattern in patterns
        if not any(condition_matches(c.name, [pattern]) for c in conditions)
    ]
    if problems:
        raise ConfigError(problems)
    kept = [c for c in conditions if condition_matches(c.name, patterns)]
    return LoadedExperiment(
        experiment=loaded.experiment.model_copy(update={"conditions": kept}),
        terrains={c.name: loaded.terrains[c.name] for c in kept if c.name in loaded.terrains},
        source=loaded.source,
    )


def load_terrain(preset: str, overrides: dict[str, Any] | None = None) -> TerrainPreset:
    """A shipped terrain preset with optional overrides, validated.

    Raises:
        ConfigError: unknown preset or invalid override.
    """
    problems: list[Problem] = []
    terrain = _resolve_terrain(preset, overrides or {}, ("terrain",), {}, "", problems)
    if problems or terrain is None:
        raise ConfigError(problems)
    return terrain


# --------------------------------------------------------------------------- reading


def _read_yaml_file(path: Path) -> tuple[Any, dict[Path_, int]]:
    file = str(path)
    if not path.exists():
        raise ConfigError([Problem("", f"no such file: {path}", None, file)])
    if path.is_dir():
        raise ConfigError([Problem("", f"{path} is a folder, not a config file", None, file)])
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError(
            [Problem("", f"cannot read {path}: {exc.strerror}", None, file)]
        ) from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(
            [Problem("", f"{path} is larger than {MAX_FILE_BYTES} bytes", None, file)]
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ConfigError([Problem("", "the file is not UTF-8 text", line, file)]) from None
    try:
        return load_yaml_with_lines(text)
    except YamlError as exc:
        raise ConfigError([Problem("", str(exc), exc.line, file)]) from None


def _apply_includes(
    raw: Any, lines: dict[Path_, int], path: Path, depth: int = 0
) -> tuple[Any, dict[Path_, int]]:
    """Merge ``include: [...]`` fragments under the including file (the file's own values win)."""
    if not isinstance(raw, dict) or "include" not in raw:
        return raw, lines
    includes = raw.pop("include")
    if isinstance(includes, str):
        includes = [includes]
    if not isinstance(includes, list) or not all(isinstance(i, str) for i in includes):
        raise ConfigError(
            [
                Problem(
                    "include",
                    "must be a file name or a list of file names",
                    lines.get(("include",)),
                    str(path),
                )
            ]
        )
    if depth > 8:
        raise ConfigError(
            [
                Problem(
                    "include",
                    "includes nested more than 8 deep (a cycle?)",
                    lines.get(("include",)),
                    str(path),
                )
            ]
        )
    merged: dict[str, Any] = {}
    for i, name in enumerate(includes):
        fragment_path = (path.parent / name).resolve()
        fragment, fragment_lines = _read_yaml_file(fragment_path)
        fragment, _ = _apply_includes(fragment, fragment_lines, fragment_path, depth + 1)
        if not isinstance(fragment, dict):
            raise ConfigError(
                [
                    Problem(
                        f"include[{i}]",
                        f"{name} must hold a mapping",
                        lines.get(("include", i)),
                        str(path),
                    )
                ]
            )
        merged = _deep_merge(merged, fragment)
    return _deep_merge(merged, raw), lines


def _apply_set(raw: dict[str, Any], item: str) -> None:
    """Apply one ``dotted.key=value`` override in place; the value is parsed as YAML."""
    if "=" not in item:
        raise ValueError(f"{item!r}: expected dotted.key=value, e.g. scoop.depth_m=0.06")
    key, _, text = item.partition("=")
    keys = [k.strip() for k in key.split(".")]
    if not all(keys):
        raise ValueError(f"{item!r}: empty key")
    try:
        value = yaml.safe_load(text) if text.strip() else None
    except yaml.YAMLError:
        value = text
    node: Any = raw
    for i, k in enumerate(keys[:-1]):
        if isinstance(node, list):
            if not k.isdigit() or int(k) >= len(node):
                raise ValueError(f"{item!r}: {'.'.join(keys[: i + 1])} is not an index of the list")
            node = node[int(k)]
            continue
        if not isinstance(node, dict):
            raise ValueError(f"{item!r}: {'.'.join(keys[:i])} is not a section")
        node = node.setdefault(k, {})
    last = keys[-1]
    if isinstance(node, dict):
        if (
            last == "type"
            and len(keys) >= 2
            and keys[-2] in TYPED_SECTIONS
            and node.get("type") != value
        ):
            allowed = TYPED_SECTIONS[keys[-2]].get(str(value))
            if allowed is not None:
                for k in [k for k in node if k not in allowed.model_fields]:
                    del node[k]
        node[last] = value
    elif isinstance(node, list) and last.isdigit() and int(last) < len(node):
        node[int(last)] = value
    else:
        raise ValueError(f"{item!r}: {'.'.join(keys[:-1])} is not a section")


# --------------------------------------------------------------------------- conditions and grid


@dataclass
class _ConditionSpec:
    name: str
    description: str
    overrides: dict[str, Any]
    grid_point: dict[str, Any]
    index: int | None  # position in ``conditions`` (None: the implicit base)
    grid_index: tuple[int, ...]
    grid_paths: tuple[str, ...]


def _expand(
    conditions_raw: Any, grid_raw: Any, lines: dict[Path_, int], file: str, problems: list[Problem]
) -> list[_ConditionSpec]:
    specs: list[_ConditionSpec] = []
    if conditions_raw is not None:
        if isinstance(conditions_raw, list) and len(conditions_raw) > MAX_GRID_POINTS:
            problems.append(
                Problem(
                    "conditions",
                    f"{len(conditions_raw)} conditions; the limit is {MAX_GRID_POINTS}",
                    lines.get(("conditions",)),
                    file,
                )
            )
            return []
        if not isinstance(conditions_raw, list):
            problems.append(
                Problem(
                    "conditions",
                    f"must be a list of conditions, got {_kind(conditions_raw)}",
                    lines.get(("conditions",)),
                    file,
                )
            )
            return []
        for i, c in enumerate(conditions_raw):
            if not isinstance(c, dict):
                problems.append(
                    Problem(
                        f"conditions[{i}]",
                        f"must be a mapping with a name, got {_kind(c)}",
                        lines.get(("conditions", i)),
                        file,
                    )
                )
                continue
            name = c.get("name")
            if not isinstance(name, str) or not name:
                problems.append(
                    Problem(
                        f"conditions[{i}].name",
                        "required text field is missing",
                        lines.get(("conditions", i)),
                        file,
                    )
                )
                continue
            overrides = {k: v for k, v in c.items() if k not in ("name", "description")}
            description = c.get("description", "")
            specs.append(
                _ConditionSpec(
                    name,
                    description if isinstance(description, str) else "",
                    overrides,
                    {},
                    i,
                    (),
                    (),
                )
            )
    if grid_raw is None:
        return specs
    if not isinstance(grid_raw, dict) or not grid_raw:
        problems.append(
            Problem(
                "grid", "must map dotted field names to lists of values", lines.get(("grid",)), file
            )
        )
        return specs
    axes: list[tuple[str, list[Any]]] = []
    for key, values in grid_raw.items():
        if not isinstance(values, list) or not values:
            problems.append(
                Problem(
                    f"grid.{key}",
                    "must be a non-empty list of values",
                    lines.get(("grid", key)),
                    file,
                )
            )
            continue
        if key.split(".")[0] not in SETUP_KEYS:
            problems.append(
                Problem(
                    f"grid.{key}",
                    f"must start with one of {', '.join(SETUP_KEYS)}",
                    lines.get(("grid", key)),
                    file,
                )
            )
            continue
        axes.append((key, values))
    if len(axes) != len(grid_raw):
        return specs
    total = math.prod(len(v) for _, v in axes) * max(1, len(specs))
    if total > MAX_GRID_POINTS:
        problems.append(
            Problem(
                "grid",
                f"expands to {total} conditions; the limit is {MAX_GRID_POINTS}",
                lines.get(("grid",)),
                file,
            )
        )
        return specs
    parents = specs or [_ConditionSpec("", "", {}, {}, None, (), ())]
    out = []
    for parent in parents:
        for combo in itertools.product(*(range(len(v)) for _, v in axes)):
            overrides = copy.deepcopy(parent.overrides)
            point = {}
            label = []
            for (key, values), j in zip(axes, combo, strict=True):
                _set_dotted(overrides, key.split("."), values[j])
                point[key] = values[j]
                label.append(f"{key.split('.')[-1]}={_label(values[j])}")
            name = "+".join(([parent.name] if parent.name else []) + label)
            out.append(
                _ConditionSpec(
                    name,
                    parent.description,
                    overrides,
                    point,
                    parent.index,
                    combo,
                    tuple(k for k, _ in axes),
                )
            )
    return out


def _label(value: Any) -> str:
    """A file-safe label of a grid value: numbers (and pi expressions) as 4 significant digits."""
    if isinstance(value, str):
        try:
            value = parse_angle_expression(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in str(value))[:40]
    return f"{value:.4g}"


def _value_at(model: BaseModel, keys: list[str]) -> Any:
    node: Any = model
    for k in keys:
        node = node.get(k) if isinstance(node, dict) else getattr(node, k, None)
    return node


def _set_dotted(d: dict[str, Any], keys: list[str], value: Any) -> None:
    for k in keys[:-1]:
        d = d.setdefault(k, {})
        if not isinstance(d, dict):
            return
    d[keys[-1]] = value


def _merge_setup(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    return _deep_merge(copy.deepcopy(base), overrides)


def _deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        b = out.get(k)
        if isinstance(b, dict) and isinstance(v, dict):
            if k in TYPED_SECTIONS and "type" in v and b.get("type", v["type"]) != v["type"]:
                model = TYPED_SECTIONS[k].get(str(v["type"]))
                b = {kk: vv for kk, vv in b.items() if model is None or kk in model.model_fields}
            out[k] = _deep_merge(b, v)
        else:
            out[k] = copy.deepcopy(v)
    return out


# --------------------------------------------------------------------------- terrain


def _resolve_terrain(
    preset: str,
    overrides: dict[str, Any],
    where: Path_,
    lines: dict[Path_, int],
    file: str,
    problems: list[Problem],
) -> TerrainPreset | None:
    preset_file = PRESET_DIR / f"{preset}.yaml"
    if not preset_file.is_file():
        known = preset_names()
        hint = difflib.get_close_matches(preset, known, n=1)
        problems.append(
            Problem(
                _fmt(where + ("preset",)),
                f"unknown terrain preset {preset!r}"
                + (f" (did you mean {hint[0]!r}?)" if hint else "")
                + f"; shipped presets: {', '.join(known)}",
                lines.get(where + ("preset",)) or lines.get(where),
                file,
            )
        )
        return None
    try:
        data, _ = load_yaml_with_lines(preset_file.read_text(encoding="utf-8"))
    except YamlError as exc:
        problems.append(
            Problem(
                _fmt(where + ("preset",)),
                f"preset file {preset_file.name} is broken: {exc}",
                exc.line,
                file,
            )
        )
        return None
    if not isinstance(data, dict):
        problems.append(
            Problem(
                _fmt(where + ("preset",)),
                f"preset file {preset_file.name} must hold a mapping",
                None,
                file,
            )
        )
        return None
    merged = _deep_merge(data, overrides)
    try:
        return TerrainPreset.model_validate(merged)
    except ValidationError as exc:
        for p in _problems_from(exc, (), {}, file):
            loc = tuple(p.path.replace("[", ".").replace("]", "").split(".")) if p.path else ()
            problems.append(
                Problem(
                    _fmt(where + ("overrides",)) + "." + p.path,
                    p.message,
                    lines.get(where + ("overrides",) + loc) or lines.get(where),
                    file,
                )
            )
        return None


def _terrain_path(spec: _ConditionSpec | None) -> Path_:
    if spec is not None and spec.index is not None and "terrain" in spec.overrides:
        return ("conditions", spec.index, "terrain")
    return ("terrain",)


# --------------------------------------------------------------------------- error messages


def _problems_from(
    exc: ValidationError, prefix: Path_, lines: dict[Path_, int], file: str, locate: bool = True
) -> list[Problem]:
    out = []
    for err in exc.errors(include_url=False):
        loc = tuple(x for x in err["loc"] if not _is_union_tag(x))
        full = prefix + loc
        line = _line_for(full, lines) if locate else None
        out.append(Problem(_fmt(full), _message(err), line, file))
    return out


def _is_union_tag(x: Any) -> bool:
    return isinstance(x, str) and x in {
        "sim",
        "ur5e",
        "kinematic",
        "impedance",
        "raic",
        "slope",
        "rock",
    }


def _locate(p: Problem, spec: _ConditionSpec, lines: dict[Path_, int], file: str) -> Problem:
    """Map an error inside an expanded condition back to where the value was written."""
    loc = _parse(p.path)
    if spec.grid_paths and p.path in spec.grid_paths:
        j = spec.grid_index[spec.grid_paths.index(p.path)]
        return Problem(f"grid.{p.path}[{j}]", p.message, lines.get(("grid", p.path, j)), file)
    if spec.index is not None and _has_path(spec.overrides, loc):
        full = ("conditions", spec.index) + loc
        return Problem(_fmt(full), p.message, _line_for(full, lines), file)
    if spec.index is not None and loc and loc[0] in ("name", "description"):
        full = ("conditions", spec.index) + loc
        return Problem(_fmt(full), p.message, _line_for(full, lines), file)
    return Problem(p.path, p.message, _line_for(loc, lines), file)


def _has_path(d: Any, loc: Path_) -> bool:
    for k in loc:
        if isinstance(d, dict) and k in d:
            d = d[k]
        elif isinstance(d, list) and isinstance(k, int) and k < len(d):
            d = d[k]
        else:
            return False
    return True


def _line_for(loc: Path_, lines: dict[Path_, int]) -> int | None:
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return None


def _fmt(loc: Path_) -> str:
    s = ""
    for k in loc:
        s += f"[{k}]" if isinstance(k, int) else (f".{k}" if s else str(k))
    return s


def _parse(path: str) -> Path_:
    out: list[str | int] = []
    for part in path.replace("]", "").replace("[", ".").split("."):
        if part:
            out.append(int(part) if part.isdigit() else part)
    return tuple(out)


def _message(err: dict[str, Any]) -> str:
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    if kind == "greater_than":
        return f"must be > {ctx['gt']}, got {_show(value)}"
    if kind == "greater_than_equal":
        return f"must be >= {ctx['ge']}, got {_show(value)}"
    if kind == "less_than":
        return f"must be < {_num(ctx['lt'])}, got {_show(value)}"
    if kind == "less_than_equal":
        return f"must be <= {_num(ctx['le'])}, got {_show(value)}"
    if kind == "extra_forbidden":
        return "unknown field" + _did_you_mean(err)
    if kind == "missing":
        return "required field is missing"
    if kind in ("float_parsing", "float_type"):
        return f"must be a number, got {_show(value)}"
    if kind in ("int_parsing", "int_type", "int_from_float"):
        return f"must be a whole number, got {_show(value)}"
    if kind in ("bool_parsing", "bool_type"):
        return f"must be true or false, got {_show(value)}"
    if kind == "finite_number":
        return f"must be a finite number, got {_show(value)}"
    if kind in ("union_tag_invalid", "literal_error"):
        expected = ctx.get("expected_tags") or ctx.get("expected")
        return f"must be one of {expected}, got {_show(value)}"
    if kind == "union_tag_not_found":
        return f"needs a 'type' field ({ctx.get('discriminator', 'type')})"
    if kind == "value_error":
        return str(ctx.get("error", err["msg"]))
    return err["msg"][0].lower() + err["msg"][1:]


def _did_you_mean(err: dict[str, Any]) -> str:
    loc = err["loc"]
    name = loc[-1] if loc else ""
    model = _model_at(loc[:-1])
    if model is None or not isinstance(name, str):
        return ""
    hint = difflib.get_close_matches(name, list(model.model_fields), n=1)
    return (
        f" (did you mean {hint[0]!r}?)" if hint else f" (allowed: {', '.join(model.model_fields)})"
    )


def _model_at(loc: tuple[Any, ...]) -> type[BaseModel] | None:
    model: Any = Experiment
    for k in loc:
        if isinstance(k, int):
            continue
        if k in ("sim", "ur5e", "kinematic", "impedance", "raic"):
            for section in TYPED_SECTIONS.values():
                if k in section:
                    model = section[k]
            continue
        field = getattr(model, "model_fields", {}).get(k)
        if field is None:
            return None
        ann = field.annotation
        model = _first_model(ann)
        if model is None:
            return None
    return model if isinstance(model, type) and issubclass(model, BaseModel) else None


def _first_model(ann: Any) -> type[BaseModel] | None:
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for arg in getattr(ann, "__args__", ()):
        m = _first_model(arg)
        if m is not None:
            return m
    return None


def _num(x: Any) -> str:
    if isinstance(x, float):
        for k, name in ((1, "pi"), (2, "pi/2"), (3, "pi/3"), (4, "pi/4"), (6, "pi/6")):
            if abs(x - math.pi / k) < 1e-12:
                return f"{name} ({x:.4g})"
    return str(x)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _kind(value: Any) -> str:
    return {dict: "a mapping", list: "a list", str: "text", type(None): "nothing"}.get(
        type(value), type(value).__name__
    )


def _dedupe(problems: list[Problem]) -> list[Problem]:
    seen: set[tuple[str, str, int | None]] = set()
    out = []
    for p in problems:
        key = (p.path, p.message, p.line)
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out
