"""The errors of extraction: bad input is a ``ValueError`` subclass whose message names
the file and the field (docs/design.md, "Pipeline"); graph files have their own,
:class:`extraction.graph.GraphFormatError`."""

from __future__ import annotations


class MapLoadError(ValueError):
    """A map file that cannot be read; the message names the file and the problem."""


class ExtractionError(ValueError):
    """The map cannot yield a graph (no free space, robot outside, ...)."""


__all__ = ["ExtractionError", "MapLoadError"]
