"""YAML loading that remembers the line of every key, so errors can say ``(line 41)``.

The document is composed into PyYAML's node tree and converted by hand, which lets us record
``path -> line`` for every mapping key and sequence item, and bound the work: an alias bomb
("billion laughs") or absurd nesting is refused with a clear message instead of exhausting memory.
"""

from __future__ import annotations

from typing import Any

import yaml

Path_ = tuple[str | int, ...]

MAX_NODES = 200_000
MAX_DEPTH = 64


class YamlError(ValueError):
    """The text is not a YAML document we accept; ``line`` is 1-based or None."""

    def __init__(self, message: str, line: int | None = None) -> None:
        super().__init__(message)
        self.line = line


def load_yaml_with_lines(text: str) -> tuple[Any, dict[Path_, int]]:
    """Parse one YAML document.

    Args:
        text: the document.

    Returns:
        (data, lines): plain Python data (dict/list/str/int/float/bool/None) and the 1-based line of
        every key path, e.g. ``{("scoop", "depth_m"): 12, ("conditions", 0): 30}``.

    Raises:
        YamlError: invalid YAML, several documents, non-string keys, or a document that expands
            beyond ``MAX_NODES`` nodes or ``MAX_DEPTH`` levels.
    """
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.composer.ComposerError as exc:
        raise YamlError(_yaml_message(exc), _yaml_line(exc)) from None
    except yaml.YAMLError as exc:
        raise YamlError(_yaml_message(exc), _yaml_line(exc)) from None
    except RecursionError:
        raise YamlError(f"YAML nested deeper than {MAX_DEPTH} levels") from None
    if node is None:
        return None, {}
    lines: dict[Path_, int] = {}
    budget = [MAX_NODES]
    constructor = yaml.SafeLoader("")

    def convert(n: yaml.Node, path: Path_, depth: int) -> Any:
        budget[0] -= 1
        if budget[0] < 0:
            raise YamlError(
                f"YAML document expands to more than {MAX_NODES} values (an alias/anchor bomb?)",
                n.start_mark.line + 1,
            )
        if depth > MAX_DEPTH:
            raise YamlError(f"YAML nested deeper than {MAX_DEPTH} levels", n.start_mark.line + 1)
        if isinstance(n, yaml.MappingNode):
            out: dict[str, Any] = {}
            for key_node, value_node in n.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise YamlError(
                        "YAML merge keys (<<) are not supported", key_node.start_mark.line + 1
                    )
                key = convert(key_node, path, depth + 1)
                if not isinstance(key, str):
                    raise YamlError(f"keys must be text, got {key!r}", key_node.start_mark.line + 1)
                if key in out:
                    raise YamlError(f"key {key!r} appears twice", key_node.start_mark.line + 1)
                lines[path + (key,)] = key_node.start_mark.line + 1
                out[key] = convert(value_node, path + (key,), depth + 1)
            return out
        if isinstance(n, yaml.SequenceNode):
            items = []
            for i, item in enumerate(n.value):
                lines[path + (i,)] = item.start_mark.line + 1
                items.append(convert(item, path + (i,), depth + 1))
            return items
        try:
            return constructor.construct_object(n, deep=True)
        except yaml.YAMLError as exc:
            raise YamlError(_yaml_message(exc), n.start_mark.line + 1) from None

    try:
        data = convert(node, (), 0)
    except RecursionError:
        raise YamlError(f"YAML nested deeper than {MAX_DEPTH} levels") from None
    return data, lines


def _yaml_line(exc: yaml.YAMLError) -> int | None:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return mark.line + 1 if mark is not None else None


def _yaml_message(exc: yaml.YAMLError) -> str:
    problem = getattr(exc, "problem", None)
    context = getattr(exc, "context", None)
    if problem:
        return f"invalid YAML: {problem}" + (f" ({context})" if context else "")
    return f"invalid YAML: {str(exc).splitlines()[0]}"
