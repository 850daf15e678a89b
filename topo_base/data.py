"""The data root: where the data that is not the project's own lives.

patrolling_sim's maps, graphs, routes and poses (BSD) and the public ROS 2 maps the
extractor is developed against (Apache-2.0) are not ours to copy into the repository.
Tests, benchmarks, make targets and evaluation suites reach them through one root:
the ``TOPOPATROL_DATA`` environment variable, by default the folder ``shared`` beside
the repository's checkout. Under it: ``anchors/patrolling_sim/`` (``maps/<name>/``,
``params/initial_poses.txt``, ``MSP/``) and ``maps/<name>/<name>.yaml``. A path in a
config may start with ``data:`` to be read under the root (``data:anchors/...``).
docs/data.md says where each piece comes from.
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "TOPOPATROL_DATA"
PREFIX = "data:"
#: the default root: ``shared`` beside the checkout that holds this package
DEFAULT_ROOT = Path(__file__).resolve().parents[2] / "shared"

__all__ = ["DataMissingError", "anchors_dir", "data_path", "data_root", "expand"]


class DataMissingError(ValueError):
    """Data outside the repository that is not where the data root says."""


def data_root() -> Path:
    """``$TOPOPATROL_DATA`` if set (and not empty), else ``shared`` beside the checkout."""
    value = os.environ.get(ENV_VAR, "")
    return Path(value).expanduser() if value else DEFAULT_ROOT


def data_path(*parts: str, must_exist: bool = True) -> Path:
    """``parts`` under the data root; a :class:`DataMissingError` saying how to get it when
    it is missing (and ``must_exist``)."""
    root = data_root()
    path = root.joinpath(*parts)
    if must_exist and not path.exists():
        raise DataMissingError(
            f"{path}: not found under the data root {root} (set {ENV_VAR} to the folder "
            "holding anchors/patrolling_sim and maps/; docs/data.md says where they come from)"
        )
    return path


def anchors_dir(must_exist: bool = True) -> Path:
    """patrolling_sim's data: ``<root>/anchors/patrolling_sim``."""
    return data_path("anchors", "patrolling_sim", must_exist=must_exist)


def expand(text: str, must_exist: bool = True) -> str:
    """A config's path with a leading ``data:`` read under the data root; others as given."""
    if not text.startswith(PREFIX):
        return text
    rest = text[len(PREFIX) :].lstrip("/")
    return str(data_path(*Path(rest).parts, must_exist=must_exist))
