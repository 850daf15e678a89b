"""Atomic file output: a reader sees the old file or the complete new one, never a part.

The data goes to a temporary file in the target's directory (so the final
``os.replace`` is a rename within one file system), is flushed and fsync'ed,
then replaces the target. On any exception, KeyboardInterrupt included, the
temporary file is removed and the target is left as it was.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_many", "atomic_write_text"]


def _target_mode(path: Path) -> int:
    """Permission bits for the output: the existing file's, else 0o666 minus the umask."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same directory + os.replace)."""
    atomic_write_many([(path, data)])


def atomic_write_many(files: list[tuple[str | os.PathLike[str], bytes]]) -> None:
    """Write several files together: every temporary file is written and synced
    before the first replaces its target, so a failure while writing (a full disk, a
    folder that refuses writes) leaves every target as it was. The renames come
    last, one by one; one failing then (a target swapped for a folder meanwhile)
    leaves the earlier targets replaced. Errors name the target, not the temporary
    file."""
    staged: list[tuple[str, Path]] = []
    path = None  # the target being written, named in an error
    try:
        for target, data in files:
            path = Path(target)
            fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            staged.append((tmp_name, path))
            with os.fdopen(fd, "wb") as f:
                f.write(bytes(data))
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp_name, _target_mode(path))
        for tmp_name, path in staged:
            os.replace(tmp_name, path)
    except OSError as exc:
        _discard(staged)
        raise OSError(f"{path}: cannot write ({exc.strerror})") from None
    except BaseException:
        _discard(staged)
        raise
    for directory in {path.parent for _, path in staged}:
        _fsync_directory(directory)


def _discard(staged: list[tuple[str, Path]]) -> None:
    """Remove the temporary files of a write that failed (those already renamed are gone)."""
    for tmp_name, _ in staged:
        try:
            os.unlink(tmp_name)
        except OSError:
            pass


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically; newlines are written as given (no translation)."""
    atomic_write_bytes(path, text.encode(encoding))


def _fsync_directory(directory: Path) -> None:
    """Best effort: make the rename durable (POSIX only; ignored where unsupported)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
