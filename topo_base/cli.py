"""The command-line front the CLIs share: an argparse whose errors are one line, and the
run of a ``main`` that turns bad input into one line and exit 2, Ctrl-C into one line
and exit 130 (never a traceback)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

__all__ = ["EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "Parser", "run_main"]


class Parser(argparse.ArgumentParser):
    """argparse that raises ValueError instead of printing its usage and exiting, so a
    bad argument is one line like every other bad input."""

    def error(self, message: str):
        raise ValueError(message)


def run_main(
    prog: str,
    body: Callable[[], str | None],
    errors: tuple[type[BaseException], ...] = (ValueError, OSError),
    interrupted: str = "interrupted",
) -> int:
    """Run ``body()``; print what it returns and return 0. An exception of ``errors`` is
    ``prog: error: ...`` on stderr and exit 2; Ctrl-C is ``prog: <interrupted>`` and
    exit 130."""
    try:
        out = body()
    except KeyboardInterrupt:
        print(f"{prog}: {interrupted}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except errors as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if out:
        print(out)
    return 0
