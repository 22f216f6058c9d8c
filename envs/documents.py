"""Bounded YAML and JSON documents, and the one-line messages every reader of a file gives.

Configs, scenario files, checkpoints' pinned kwargs and the rig config all go through these, so a bad
file reads the same wherever it is loaded: ``<source>: <dotted field>: <what is wrong> (+N more)``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import yaml
from pydantic import ValidationError


@dataclass(frozen=True)
class DocumentLimits:
    """How large a parsed YAML or JSON document may be, counted with every alias expanded (an alias is a
    reference in memory, but whatever walks the document later, a JSON dump or a validator, expands it)."""

    max_values: int  # every mapping, sequence, key and scalar counts one
    max_chars: int  # characters of every string, keys included
    max_depth: int  # mappings and sequences nested in each other

    def too_deep(self) -> str:
        """The message of a document nested deeper than ``max_depth``."""
        return f"nested more than {self.max_depth} levels deep"


class DocumentError(ValueError):
    """A document past its :class:`DocumentLimits`: ``path`` leads to the field (``()`` = the top level),
    ``where`` is that path dotted, ``what`` is wrong."""

    def __init__(self, path: list[Any] | tuple[Any, ...], what: str) -> None:
        self.path, self.where, self.what = tuple(path), dotted(path), what
        super().__init__(f"{self.where}: {what}" if path else what)


def short(text: str, limit: int = 80) -> str:
    """``text`` cut to ``limit`` characters (an error message stays short whatever the input holds)."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def dotted(path: list[Any] | tuple[Any, ...]) -> str:
    """``["env", "kwargs", 0]`` -> ``env.kwargs.0``, each part and the number of parts bounded."""
    parts = [short(str(p), 40) for p in path]
    return ".".join(parts) if len(parts) <= 8 else ".".join(parts[:6]) + f"... ({len(parts)} levels)"


def yaml_problem(err: yaml.YAMLError) -> str:
    """One line for a YAML error: what is wrong and where (PyYAML's own message spans several lines)."""
    if isinstance(err, yaml.MarkedYAMLError):
        text = err.problem or err.context or type(err).__name__
        mark = err.problem_mark or err.context_mark
        if mark is not None:
            text += f" at line {mark.line + 1}, column {mark.column + 1}"
    else:
        text = (str(err).splitlines() or [type(err).__name__])[0]
    return short(" ".join(text.split()), 200)


class _LimitedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that stops composing past ``max_depth`` levels instead of recursing until
    Python's ``RecursionError``."""

    def __init__(self, stream: str, limits: DocumentLimits) -> None:
        super().__init__(stream)
        self.limits = limits
        self.path: list[object] = []

    # types-PyYAML types ``index`` as int; PyYAML passes the key node, the item's position or None
    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node | None:
        if parent is None:
            return super().compose_node(parent, index)  # type: ignore[arg-type]  # see above
        # a mapping value comes with its key node, a sequence item with its position, a key with None
        part = index.value if isinstance(index, yaml.ScalarNode) else "?" if index is None else index
        self.path.append(part)
        try:
            if len(self.path) > self.limits.max_depth:
                raise DocumentError(self.path, self.limits.too_deep())
            return super().compose_node(parent, index)  # type: ignore[arg-type]  # see above
        finally:
            self.path.pop()


def check_document(data: Any, limits: DocumentLimits, hint: str = " (a YAML alias bomb?)") -> None:
    """Raise :class:`DocumentError` if ``data``, with every shared (aliased) part counted each time it
    appears, is larger or deeper than ``limits`` or contains itself. Each shared part is walked once."""
    seen: dict[int, tuple[int, int, int]] = {}  # id -> (values, chars, height) of a walked container
    open_: set[int] = set()

    def visit(obj: Any, path: list[Any]) -> tuple[int, int, int]:
        if isinstance(obj, str | bytes):
            return 1, len(obj), 0
        if not isinstance(obj, dict | list | tuple | set | frozenset):
            return 1, 0, 0
        if id(obj) in open_:
            raise DocumentError(path, "the document contains itself (a recursive YAML alias)")
        if id(obj) in seen:
            values, chars, height = seen[id(obj)]
        else:
            if len(path) >= limits.max_depth:
                raise DocumentError(path, limits.too_deep())
            open_.add(id(obj))
            values, chars, height = 1, 0, 1
            for key, value in obj.items() if isinstance(obj, dict) else enumerate(obj):
                if isinstance(obj, dict):
                    values, chars = values + 1, chars + (len(key) if isinstance(key, str) else 0)
                v, c, h = visit(value, [*path, key])
                values, chars, height = values + v, chars + c, max(height, h + 1)
                if values > limits.max_values:
                    raise DocumentError(
                        path, f"the document expands to more than {limits.max_values:,} values{hint}"
                    )
                if chars > limits.max_chars:
                    raise DocumentError(
                        path,
                        f"the document expands to more than {limits.max_chars:,} characters of text{hint}",
                    )
            open_.discard(id(obj))
            seen[id(obj)] = values, chars, height
        if len(path) + height > limits.max_depth:
            raise DocumentError(path, limits.too_deep())
        return values, chars, height

    visit(data, [])


def load_yaml_limited(text: str, limits: DocumentLimits) -> Any:
    """``yaml.safe_load(text)`` within ``limits``: raises :class:`DocumentError` past them, and
    ``yaml.YAMLError`` for text that is not YAML or holds a tag safe loading refuses."""
    loader = _LimitedLoader(text, limits)
    try:
        data = loader.get_single_data()
    finally:
        loader.dispose()
    check_document(data, limits)
    return data


def format_validation_error(source: str, err: ValidationError) -> str:
    """``source: agent.tau: Input should be a finite number (+1 more)``: pydantic's first error, on one
    line (the CLI prints an error as one line)."""
    first = err.errors()[0]
    where = dotted(first["loc"]) or "(top level)"
    kind = "unknown key" if first["type"] == "extra_forbidden" else " ".join(first["msg"].split())
    more = f" (+{err.error_count() - 1} more)" if err.error_count() > 1 else ""
    return f"{source}: {short(where, 200)}: {short(kind, 300)}{more}"
