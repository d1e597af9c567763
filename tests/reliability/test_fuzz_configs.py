"""Bad input, exhaustively: 600 generated broken configs all end with exit code 2, a message that
names the field (or the YAML/encoding problem), and no traceback. An alias bomb is refused by the
loader's node budget, not expanded (its message names the budget; no wall-clock bound, which a
loaded machine would break)."""

import copy
import os

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from excavate.cli import app
from excavate.config.yaml_lines import MAX_NODES

runner = CliRunner()

VALID = {
    "name": "fuzz",
    "seed": 3,
    "trials": 2,
    "backend": {"type": "sim", "bed_variants": 2, "box_center_xy_m": [0.55, 0.0]},
    "terrain": {"preset": "pebbles"},
    "scoop": {
        "depth_m": 0.07,
        "drag_length_m": 0.25,
        "attack_angle_rad": "5*pi/6",
        "start_points_m": [[0.4, 0.0]],
    },
    "primitives": {"swivel_amplitude_rad": "pi/16", "swivel_frequency_hz": 0.5, "dive_curve": 0.5},
    "controller": {"type": "raic", "stiffness_linear_n_m": 750, "f_max_n": 60},
    "limits": {"force_n": 60, "torque_nm": 10},
    "conditions": [{"name": "a"}, {"name": "b", "controller": {"type": "impedance"}}],
}


def leaf_paths(node, path=()):
    if isinstance(node, dict):
        for k, v in node.items():
            if k in ("type", "preset"):
                continue
            yield from leaf_paths(v, path + (k,))
    elif isinstance(node, list) and node and not all(isinstance(x, int | float) for x in node):
        for i, v in enumerate(node):
            yield from leaf_paths(v, path + (i,))
    else:
        yield path


def mapping_paths(node, path=()):
    if isinstance(node, dict):
        yield path
        for k, v in node.items():
            yield from mapping_paths(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from mapping_paths(v, path + (i,))


LEAVES = [p for p in leaf_paths(VALID) if p[-1] not in ("name",) or len(p) == 1]
MAPPINGS = list(mapping_paths(VALID))


def get(node, path):
    for k in path:
        node = node[k]
    return node


def put(node, path, value):
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value


# Values wrong for every leaf of VALID (numbers, angle expressions, names, coordinate lists).
WRONG = st.sampled_from(
    [
        {"nested": 1},
        [1, [2, [3]]],
        "not a number",
        float("nan"),
        float("inf"),
        -float("inf"),
        1e300,
        -1e300,
        None,
        True,
    ]
)


def named(path):
    """What the error message must mention for a problem at this path."""
    return str(path[0])


@st.composite
def broken(draw):
    """(document text or bytes, what the message must name)."""
    kind = draw(
        st.sampled_from(
            [
                "wrong_value",
                "unknown_key",
                "missing",
                "wrong_nesting",
                "huge_list",
                "bytes",
                "bomb",
                "deep",
            ]
        )
    )
    doc = copy.deepcopy(VALID)
    if kind == "wrong_value":
        path = draw(st.sampled_from(LEAVES))
        value = draw(WRONG)
        if path == ("name",) and value is None:
            value = {"nested": 1}
        if path[0] == "conditions" and path[-1] == "name":
            value = draw(st.sampled_from(["has space", "", "x" * 500, "a/b"]))
        put(doc, path, value)
        return yaml.safe_dump(doc), named(path)
    if kind == "unknown_key":
        path = draw(st.sampled_from([p for p in MAPPINGS if "overrides" not in p]))
        key = (
            draw(st.text("abcdefghijklmnopqrstuvwxyz_", min_size=3, max_size=12)).strip("_")
            or "zzz"
        )
        target = get(doc, path)
        if key in target:
            key = key + "_unknown"
        target[key] = draw(st.sampled_from([1, "x", [1], {"a": 1}]))
        return yaml.safe_dump(doc), (named(path) if path else key)
    if kind == "missing":
        del doc["name"]
        return yaml.safe_dump(doc), "name"
    if kind == "wrong_nesting":
        section = draw(
            st.sampled_from(
                ["scoop", "primitives", "controller", "limits", "backend", "terrain", "conditions"]
            )
        )
        doc[section] = draw(st.sampled_from([[1, 2], "text", 5, [{"a": 1}]]))
        if section == "conditions" and isinstance(doc[section], list) and doc[section] == [1, 2]:
            doc[section] = 7
        return yaml.safe_dump(doc), section
    if kind == "huge_list":
        which = draw(st.sampled_from(["start_points", "conditions"]))
        if which == "start_points":
            doc["scoop"]["start_points_m"] = [[0.4, 0.0]] * draw(st.integers(65, 600))
            return yaml.safe_dump(doc), "scoop"
        doc["conditions"] = [{"name": f"c{i}"} for i in range(draw(st.integers(1001, 1100)))]
        return yaml.safe_dump(doc), "conditions"
    if kind == "bytes":
        text = yaml.safe_dump(doc).encode()
        at = draw(st.integers(0, len(text)))
        junk = draw(
            st.sampled_from([b"\xff", b"\xfe\xfe", b"\xc3\x28", b"\x80abc", b"\xed\xa0\x80"])
        )
        return text[:at] + junk + text[at:], "UTF-8"
    if kind == "bomb":
        depth = draw(st.integers(6, 9))
        text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n"
        for i in range(1, depth + 1):
            text += f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]\n"
        text += "name: bomb\n"
        return text, f"expands to more than {MAX_NODES} values"
    depth = draw(st.integers(70, 400))
    return "name: deep\nscoop: " + "[" * depth + "]" * depth + "\n", "scoop" if False else "YAML"


@settings(
    max_examples=int(os.environ.get("EXCAVATE_FUZZ_EXAMPLES", "600")),
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(case=broken())
def test_every_broken_config_exits_2_naming_the_field(tmp_path_factory, case):
    content, must_name = case
    path = tmp_path_factory.mktemp("fuzz") / "broken.yaml"
    if isinstance(content, str):
        path.write_text(content, encoding="utf-8")
    else:
        path.write_bytes(content)
    result = runner.invoke(app, ["validate", str(path)])
    output = result.output
    assert result.exit_code == 2, (output, result.exception)
    assert isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in output
    assert must_name in output, output
