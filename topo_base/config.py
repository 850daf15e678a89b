"""Reading YAML files that must hold a mapping, with one-line errors naming the file;
did-you-mean hints for unknown names; the type tests their values are checked with."""

from __future__ import annotations

import difflib
import math
import numbers
import os
import re
import stat
from pathlib import Path

import numpy as np
import yaml

from .paths import path_problem


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads ``1e-3`` as a number, as YAML 1.2 does (1.1 wants ``1.0e-3``)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def read_mapping(path: str | os.PathLike, what: str = "config file") -> dict:
    """The mapping in a YAML file ({} for an empty file); ValueError naming the file otherwise."""
    path = Path(path)
    if "\x00" in str(path):
        raise ValueError(f"{str(path)!r}: contains a NUL byte; give a file path")
    try:
        mode = path.stat().st_mode
    except OSError as exc:
        raise ValueError(path_problem(path, exc, what)) from None
    if stat.S_ISDIR(mode):
        raise ValueError(f"{path}: is a folder, not a {what}")
    if not stat.S_ISREG(mode):
        raise ValueError(f"{path}: is not a regular file (a pipe or a device?)")
    try:
        doc = yaml.load(path.read_text(), Loader=_Loader)  # noqa: S506 - a SafeLoader
    except OSError as exc:
        raise ValueError(path_problem(path, exc, what)) from None
    except RecursionError:
        raise ValueError(f"{path}: not valid YAML (nested too deeply)") from None
    except (yaml.YAMLError, ValueError) as exc:  # ValueError: an int of over 4300 digits, ...
        raise ValueError(f"{path}: not valid YAML ({yaml_problem(exc)})") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: expected a mapping of key: value")
    return doc


def yaml_problem(exc: Exception) -> str:
    """The first line of a YAML parse error (or of the ValueError of a value it built)."""
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0].split("; use sys.")[0]


def did_you_mean(word: str, choices) -> str:
    """``"; did you mean 'x'?"`` for the closest of ``choices``, or ``""`` if none is close."""
    close = difflib.get_close_matches(str(word), list(choices), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def unknown_key(where: str, key: str, known) -> ValueError:
    """A ValueError for an unknown key, with a did-you-mean and the known keys."""
    hint = did_you_mean(key, known)
    return ValueError(f"{where}: unknown key '{key}'{hint} (known: {', '.join(known)})")


def is_integer(value) -> bool:
    """True for an int (Python's or numpy's) that is not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def is_number(value) -> bool:
    """True for a real number (Python's or numpy's) that is not a bool; may be NaN or inf."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def finite_number(value) -> bool:
    """True for a real number (not a bool) that is neither NaN nor infinite, nor an int
    too large for a float."""
    if not is_number(value):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond the float range
        return False


def finite_xy(value, kinds: tuple[type, ...] = (list, tuple)) -> bool:
    """True for a sequence of the given ``kinds`` whose first two items are finite numbers."""
    return isinstance(value, kinds) and len(value) >= 2 and all(map(finite_number, value[:2]))
