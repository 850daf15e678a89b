"""The command-line front the CLIs share: an argparse whose errors are one line, with
``--version`` and help texts free of reST markup that show the defaults; ``--set
key=value`` items read as typed YAML values; and the run of a ``main`` that turns bad
input into one line and exit 2, Ctrl-C into one line and exit 130 (never a
traceback)."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from importlib import metadata

import yaml

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
#: the distribution whose version ``--version`` prints
DISTRIBUTION = "topopatrol"

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INTERRUPTED",
    "Parser",
    "package_version",
    "parse_set",
    "plain_text",
    "run_main",
]

# ``literal`` -> literal; :mod:`x.y` (any role) -> x.y
_ROLE = re.compile(r":[a-z]+:`~?([^`]+)`")
_LITERAL = re.compile(r"``([^`]+)``")


def plain_text(text: str) -> str:
    """``text`` without reST markup: roles (:mod:`x`) and double backticks dropped."""
    return _LITERAL.sub(r"\1", _ROLE.sub(r"\1", text))


def package_version() -> str:
    """TopoPatrol's installed version ("unknown" when it is not installed)."""
    try:
        return metadata.version(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return "unknown"


class _HelpFormatter(argparse.HelpFormatter):
    """Plain-text help: no reST markup, and each option's default shown when it has one
    worth showing (not None, False or a suppressed one) and its help does not say it."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(plain_text(text))

    def _get_help_string(self, action: argparse.Action) -> str:
        text = plain_text(action.help or "")
        default = action.default
        # identity, not ==: a default of 0 is shown, False (a switch's) is not
        hidden = default is None or default is False or default is argparse.SUPPRESS
        shown = (
            not hidden
            and default != []
            and not isinstance(action, (argparse._HelpAction, argparse._VersionAction))
        )
        if shown and "default" not in text:
            text += " (default: %(default)s)"
        return text


class Parser(argparse.ArgumentParser):
    """argparse that raises ValueError instead of printing its usage and exiting, so a
    bad argument is one line like every other bad input; it has ``--version`` and its
    help is plain text with the defaults shown."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)
        self.add_argument(
            "--version",
            action="version",
            version=f"{self.prog} (topopatrol) {package_version()}",
            help="print the version and exit",
        )

    def error(self, message: str):
        raise ValueError(message)


#: numbers YAML 1.1 leaves as strings: "1e-3", "2E5" (no dot); not "nan" or "inf"
_EXPONENT_NUMBER = re.compile(r"[-+]?(\d[\d_]*\.?\d*|\.\d+)[eE][-+]?\d+")


def parse_set(items: list[str], option: str = "--set") -> dict:
    """``KEY=VALUE`` items as {key: value}, each value read as YAML (a number, list, bool,
    mapping or string; ``1e-3`` is a number); ValueError naming the item otherwise."""
    out: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        shown = item if len(item) <= 60 else item[:57] + "..."
        if not sep or not key.strip():
            raise ValueError(f"{option} {shown!r}: expected key=value")
        try:
            parsed = yaml.safe_load(value)
        except (yaml.YAMLError, ValueError, RecursionError):  # ValueError: 4300+ digits
            raise ValueError(
                f"{option} {shown!r}: value is not a number, list, bool or string"
            ) from None
        if isinstance(parsed, str) and _EXPONENT_NUMBER.fullmatch(parsed.strip()):
            parsed = float(parsed)  # YAML 1.1 reads "1e1" as a string; a number is meant
        out[key.strip()] = parsed
    return out


def run_main(
    prog: str,
    body: Callable[[], str | None],
    errors: tuple[type[BaseException], ...] = (ValueError, OSError),
    interrupted: str = "interrupted",
) -> int:
    """Run ``body()``; print what it returns and return 0. An exception of ``errors`` is
    ``prog: error: ...`` on stderr and exit 2; Ctrl-C is ``prog: <interrupted>`` and
    exit 130; ``--help`` and ``--version`` return 0."""
    try:
        out = body()
    except KeyboardInterrupt:
        print(f"{prog}: {interrupted}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except errors as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SystemExit as exc:  # argparse after --help or --version
        if exc.code in (0, None):
            return 0
        raise
    if out:
        print(out)
    return 0
