"""Config files and presets: what ``make_params`` reads before the keyword overrides.

A config is a YAML file, a dict, or a preset's bare name (``plan``; the presets are
the YAML files of ``extraction/presets/``, and a file of that name is given as
``./plan`` or ``plan.yaml``). A config's ``base: NAME`` (a preset, or a config file
relative to the one naming it) is read first, and the config's own values win;
chains stop at ``MAX_BASE_DEPTH`` files and never loop.
"""

from __future__ import annotations

import os
from pathlib import Path

from topo_base.config import read_mapping

#: presets shipped with the package (docs/extraction.md, "Presets"): a config named by
#: one (no file of that name) is that preset, and a config's ``base:`` may name one
PRESETS_DIR = Path(__file__).resolve().parent / "presets"
#: how deep ``base:`` may chain configs
MAX_BASE_DEPTH = 4


def preset_names() -> list[str]:
    """The presets' names (``plan``: the rules for clean plans)."""
    return sorted(p.stem for p in PRESETS_DIR.glob("*.yaml"))


def config_chain(config: str | os.PathLike | dict, where: str) -> list[tuple[dict, str]]:
    """(mapping, where it came from) of ``config`` (a path, a preset's name or a dict)
    and, first, of the configs its ``base:`` names."""
    if isinstance(config, dict):
        return _with_base(dict(config), where, Path.cwd(), ())
    return _config_chain(_config_path(config), where)


def _config_path(config: str | os.PathLike, folder: Path = Path()) -> Path:
    """A config's file: a preset's, if ``config`` is a preset's bare name (a file of that
    name is given as ``./plan`` or ``plan.yaml``), else the path, relative to ``folder``."""
    text = os.fspath(config)
    return PRESETS_DIR / f"{text}.yaml" if text in preset_names() else folder / config


def _config_chain(path: Path, where: str, seen: tuple[Path, ...] = ()) -> list[tuple[dict, str]]:
    """(mapping, where) of a config file and, first, the configs its ``base:`` names."""
    return _with_base(read_mapping(path), where, path.parent, (*seen, path.resolve()))


def _with_base(
    mapping: dict, where: str, folder: Path, seen: tuple[Path, ...]
) -> list[tuple[dict, str]]:
    base = mapping.pop("base", None)
    if base is None:
        return [(mapping, where)]
    if not isinstance(base, str) or not base:
        raise ValueError(
            f"{where}: 'base' must be a preset ({', '.join(preset_names())}) or a config "
            f"file (relative to this one), got {base!r}"
        )
    path = _config_path(base, folder)
    if path.resolve() in seen:
        raise ValueError(f"{where}: 'base: {base}' leads back to a config already read (a cycle)")
    if len(seen) >= MAX_BASE_DEPTH:
        raise ValueError(f"{where}: 'base' chains more than {MAX_BASE_DEPTH} configs")
    if not path.is_file():
        raise ValueError(f"{where}: 'base: {base}' is no preset and no file ({path})")
    return [*_config_chain(path, str(path), seen), (mapping, where)]


__all__ = ["MAX_BASE_DEPTH", "PRESETS_DIR", "config_chain", "preset_names"]
