"""File-path arguments and the one-line messages for paths that cannot be used.

``path_arg`` checks a path given to a public function (a ``ValueError`` naming the
function and the argument, not Python's ``TypeError``); ``path_problem`` words an
``OSError`` met while reading a path: a missing file, a symbolic link loop, a
permission denied, ...
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

__all__ = ["is_link_loop", "path_arg", "path_problem"]


def path_arg(value, name: str, where: str) -> Path:
    """``value`` as a Path: a str or ``os.PathLike``; else a ValueError naming ``where``
    (the function) and ``name`` (the argument)."""
    text = os.fspath(value) if isinstance(value, os.PathLike) else value
    if not isinstance(text, str):
        got = "None" if value is None else type(value).__name__
        raise ValueError(f"{where}: {name} must be a file path (a str or pathlib.Path), got {got}")
    if "\x00" in text:
        raise ValueError(f"{where}: {name} {text!r} contains a NUL byte; give a file path")
    return Path(text)


def path_problem(path: Path | str, exc: OSError, what: str = "file") -> str:
    """One line for ``exc``, raised reading ``path`` (a ``what``): names the path and the cause."""
    if exc.errno == errno.ELOOP:
        article = "an" if what[:1] in "aeiou" else "a"
        return (
            f"{path}: is a symbolic link loop (it leads back to itself); "
            f"point it at {article} {what}"
        )
    if exc.errno in (errno.ENOENT, errno.ENOTDIR):
        return f"{path}: no such {what}"
    if exc.errno == errno.EISDIR:
        return f"{path}: is a folder, not a {what}"
    return f"{path}: cannot read ({exc.strerror or exc})"


def is_link_loop(path: Path | str) -> bool:
    """True if ``path`` is a symbolic link that cannot be resolved because of a loop."""
    try:
        os.stat(path)
    except OSError as exc:
        return exc.errno == errno.ELOOP
    except ValueError:  # a NUL byte
        return False
    return False
