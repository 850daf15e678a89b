"""Atomic file output: a reader sees the old file or the complete new one, never a part.

The data goes to a temporary file in the target's directory (so the final
``os.replace`` is a rename within one file system), is flushed and fsync'ed,
then replaces the target. On any exception, KeyboardInterrupt included, the
temporary file is removed and the target is left as it was.

A writer killed outright (``kill -9``, a power cut) cannot clean up: its temporary
file ``.{name}.{pid}.XXXXXXXX.tmp`` stays. The next write of the same target removes
the temporaries of ``name`` whose writer (the PID in the name) is no longer running
and leaves those of live processes alone.
"""

from __future__ import annotations

import errno
import os
import re
import tempfile
from pathlib import Path

__all__ = [
    "atomic_write_bytes",
    "atomic_write_many",
    "atomic_write_text",
    "check_target",
    "remove_stale_temporaries",
]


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
    file; a target no write can go to (a symbolic link loop) is a ValueError, raised
    before anything is written."""
    staged: list[tuple[str, Path]] = []
    path = None  # the target being written, named in an error
    for target, _ in files:
        check_target(Path(target))
    try:
        for target, data in files:
            path = Path(target)
            _remove_stale_temporaries(path)
            fd, tmp_name = tempfile.mkstemp(
                prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent
            )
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


def check_target(path: Path) -> None:
    """A ValueError for a target that no write could go to: a symbolic link loop."""
    try:
        os.stat(path)
    except ValueError:  # os.stat's "embedded null byte"
        raise ValueError(f"{str(path)!r}: contains a NUL byte; give a file path") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ValueError(
                f"{path}: is a symbolic link loop (it leads back to itself); "
                "remove it or give another output file"
            ) from None


def _remove_stale_temporaries(path: Path) -> None:
    """Remove the temporary files of ``path`` left by writers no longer running."""
    remove_stale_temporaries(path.parent, re.escape(path.name))


def remove_stale_temporaries(folder: str | os.PathLike[str], names: str) -> None:
    """Remove the temporary files in ``folder`` of targets whose name matches the regular
    expression ``names``, left by writers that are no longer running (killed before they
    could clean up); a live writer's are left alone. POSIX only: the liveness test is
    ``os.kill(pid, 0)``, which elsewhere would end the process."""
    if os.name != "posix":
        return
    # mkstemp's random part is 8 characters of [a-z0-9_]: no dot, so the PID is unambiguous
    pattern = re.compile(rf"\.(?:{names})\.([0-9]{{1,10}})\.[a-z0-9_]{{8}}\.tmp")
    try:
        entries = os.listdir(folder)
    except OSError:
        return  # a missing folder has no temporaries; a write reports its problem
    for name in entries:
        match = pattern.fullmatch(name)
        if match is None or _is_running(int(match[1])):
            continue
        try:
            os.unlink(Path(folder) / name)
        except OSError:
            pass  # removed meanwhile by another writer, or not ours to remove


def _is_running(pid: int) -> bool:
    """True unless no process has PID ``pid`` (one of another user's counts as running)."""
    if pid <= 0:
        return True  # not a writer's PID: leave the file alone
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):  # PermissionError: it runs as another user
        return True
    return True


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
