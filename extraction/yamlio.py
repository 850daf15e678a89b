"""Reading YAML files that must hold a mapping, with one-line errors naming the file;
did-you-mean hints for unknown names; the type tests their values are checked with."""

from __future__ import annotations

import difflib
import math
import numbers
import os
import re
from pathlib import Path

import numpy as np
import yaml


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
    if not path.is_file():
        raise ValueError(f"{path}: no such {what}")
    try:
        doc = yaml.load(path.read_text(), Loader=_Loader)  # noqa: S506 - a SafeLoader
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: expected a mapping of key: value")
    return doc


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
    """True for a real number (not a bool) that is neither NaN nor infinite."""
    return is_number(value) and math.isfinite(value)


def finite_xy(value, kinds: tuple[type, ...] = (list, tuple)) -> bool:
    """True for a sequence of the given ``kinds`` whose first two items are finite numbers."""
    return isinstance(value, kinds) and len(value) >= 2 and all(map(finite_number, value[:2]))
