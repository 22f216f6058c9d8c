"""Read a YAML config (and the configs it ``extends``), apply ``--set a.b=value`` overrides, validate into
:class:`ExperimentConfig`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from distributed.config import ExperimentConfig
from envs.documents import (
    DocumentError,
    DocumentLimits,
    check_document,
    format_validation_error,
    load_yaml_limited,
    short,
    yaml_problem,
)
from envs.trees import merge_trees

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
CONFIG_LIMITS = DocumentLimits(max_values=100_000, max_chars=1_000_000, max_depth=32)
"""A config file or one ``--set`` value, aliases expanded (the shipped configs: at most 323 values, 6 levels
deep). Past these a run would write a config.json of hundreds of MB, or recurse until Python gives up.
A config merged with what it extends is held to them too."""
MAX_CONFIG_FILES = 32
"""Files one config may read through ``extends``, itself included (the shipped recipes read at most 4)."""


class ConfigError(ValueError):
    """A config problem, as one line that names the file, the field and what is wrong."""


def resolve_config_path(name: str | Path) -> Path:
    """A path as given, or a bare name looked up in ``deploy/configs/`` (``laptop`` -> ``laptop.yaml``)."""
    path = Path(name)
    if path.is_file():
        return path
    for candidate in (CONFIG_DIR / path, CONFIG_DIR / f"{path}.yaml"):
        if candidate.is_file():
            return candidate
    raise ConfigError(f"config file not found: {name}")


def parse_override(item: str) -> tuple[list[str], Any]:
    """``"a.b=3"`` -> ``(["a", "b"], 3)``; the value is parsed as YAML (numbers, lists, null, ...)."""
    if "=" not in item:
        raise ConfigError(f"--set {short(item)!r}: expected KEY=VALUE, e.g. agent.tau=0.005")
    key, _, raw = item.partition("=")
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set {short(item)!r}: empty key")
    try:
        value = load_yaml_limited(raw, CONFIG_LIMITS) if raw != "" else ""
    except DocumentError as e:
        raise ConfigError(f"--set {'.'.join(filter(None, (short(key), e.where)))}: {e.what}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"--set {short(item)!r}: cannot parse value ({yaml_problem(e)})") from None
    return key.split("."), value


def _apply(tree: dict[str, Any], path: list[str], value: Any) -> None:
    node = tree
    for part in path[:-1]:
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict):
            raise ConfigError(f"--set {'.'.join(path)}: {part!r} is not a section")
        node = child
    node[path[-1]] = value


def override_config(cfg: ExperimentConfig, overrides: list[str]) -> ExperimentConfig:
    """``cfg`` with ``--set`` overrides applied and validated again (used by ``--resume``)."""
    tree = cfg.model_dump(mode="json")
    for item in overrides:
        _apply(tree, *parse_override(item))
    try:
        return ExperimentConfig.model_validate(tree)
    except ValidationError as e:
        raise ConfigError(format_validation_error("checkpoint config", e)) from None


def _read_tree(file: Path) -> dict[str, Any]:
    """The mapping one YAML file holds, within :data:`CONFIG_LIMITS`."""
    try:
        loaded = load_yaml_limited(file.read_text(), CONFIG_LIMITS)
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{file}: cannot read the file ({short(str(e), 200)})") from None
    except DocumentError as e:
        raise ConfigError(f"{file}: {e}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{file}: not valid YAML ({yaml_problem(e)})") from None
    if loaded is not None and not isinstance(loaded, dict):
        raise ConfigError(f"{file}: the top level must be a mapping")
    return loaded or {}


def _base_names(file: Path, tree: dict[str, Any]) -> list[str]:
    """The names under ``extends`` (removed from ``tree``): one name or a list of them."""
    names = tree.pop("extends", [])
    names = [names] if isinstance(names, str) else names
    if not isinstance(names, list) or not all(isinstance(n, str) and n for n in names):
        raise ConfigError(f"{file}: extends: expected a config name or a list of names")
    return names


def find_base(file: Path, name: str) -> Path:
    """The config ``name`` that ``file`` extends: looked up next to ``file`` and in its ``base/``, then in
    ``deploy/configs/`` and its ``base/`` (``td3`` -> ``deploy/configs/base/td3.yaml``)."""
    for folder in dict.fromkeys((file.parent, file.parent / "base", CONFIG_DIR, CONFIG_DIR / "base")):
        for candidate in (folder / name, folder / f"{name}.yaml"):
            if candidate.is_file():
                return candidate
    raise ConfigError(
        f"{file}: extends {short(name)!r}: no such config (next to it, in deploy/configs/ or their base/)"
    )


def _compose(file: Path, chain: tuple[Path, ...], read: list[Path]) -> dict[str, Any]:
    """``file`` laid over the configs it extends, in order; ``chain`` holds the files extending it (and
    itself), resolved, and ``read`` every file read so far in this load."""
    read.append(file)
    if len(read) > MAX_CONFIG_FILES:
        raise ConfigError(f"{file}: extends reads more than {MAX_CONFIG_FILES} config files")
    tree = _read_tree(file)
    merged: dict[str, Any] = {}
    for name in _base_names(file, tree):
        base = find_base(file, name)
        key = base.resolve()
        if key in chain:
            loop = " -> ".join(p.name for p in (*chain[chain.index(key) :], key))
            raise ConfigError(f"{file}: extends {short(name)!r}: a cycle ({loop})")
        merged = merge_trees(merged, _compose(base, (*chain, key), read))
    return merge_trees(merged, tree)


def read_config_tree(file: Path) -> dict[str, Any]:
    """The mapping ``file`` describes, merged with what it extends and held to :data:`CONFIG_LIMITS`."""
    tree = _compose(file, (file.resolve(),), [])
    try:
        check_document(tree, CONFIG_LIMITS, hint=" (with what it extends)")
    except DocumentError as e:
        raise ConfigError(f"{file}: {e}") from None
    return tree


def load_config(path: str | Path | None, overrides: Sequence[str] = ()) -> ExperimentConfig:
    """Validated config from ``path`` (or the defaults) plus overrides; raises :class:`ConfigError`."""
    tree: dict[str, Any] = {}
    source = "defaults"
    if path is not None:
        file = resolve_config_path(path)
        source = str(file)
        tree = read_config_tree(file)
    for item in overrides:
        _apply(tree, *parse_override(item))
    try:
        return ExperimentConfig.model_validate(tree)
    except ValidationError as e:
        raise ConfigError(format_validation_error(source, e)) from None
