"""Atomic file writes: write a temporary file beside the target, then rename it.

Only regular files are replaced: a target that is a directory, a device (``/dev/null``,
``/dev/full``), a FIFO or a socket is refused before anything is written. A symbolic link
is written through: its target file is replaced and the link stays.
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "atomic_dir", "check_writable_target", "current_umask",
           "NotARegularFileError"]

_umask_lock = threading.Lock()


class NotARegularFileError(OSError):
    """The target of a write exists and is not a regular file."""


def current_umask() -> int:
    """The process's umask, read without changing it where the system can tell."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _umask_lock:                     # elsewhere: set and restore, once at a time
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def check_writable_target(path: str | os.PathLike[str]) -> Path:
    """The file a write to ``path`` replaces (a link's target); refuse what is no file.

    Raises :class:`NotARegularFileError` naming ``path`` when it exists as something
    other than a regular file (or a link to one).
    """
    path = Path(path)
    real = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = real.stat().st_mode
    except FileNotFoundError:
        return real
    except OSError as exc:
        raise OSError(exc.errno, f"{path}: {exc.strerror}") from None
    if not stat.S_ISREG(mode):
        kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file"
        raise NotARegularFileError(f"{path}: {kind}; refusing to replace it")
    return real


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path in ``path``'s folder; rename it onto ``path`` on success.

    On an exception the temporary file is removed and ``path`` is left untouched, so a
    reader never sees a half-written file. The result gets the usual permissions
    (0666 less the umask), not the private ones of a temporary file. An error of the
    file system (disk full, no permission) names ``path``.
    """
    shown = Path(path)
    path = check_writable_target(shown)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}",
                                   dir=path.parent)
    except OSError as exc:
        raise OSError(exc.errno, f"{shown}: cannot write ({exc.strerror})") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~current_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and not isinstance(exc, NotARegularFileError) \
                and exc.errno is not None and exc.filename in (None, tmp, str(tmp)):
            raise OSError(exc.errno, f"{shown}: cannot write ({exc.strerror})") from None
        raise


@contextmanager
def atomic_dir(path: str | os.PathLike[str], *, replace: bool = False,
               tag: str = "writing") -> Iterator[Path]:
    """Yield a new hidden folder beside ``path``; on success it becomes ``path``.

    So a folder of many files (a dataset, a capture, an export) is complete or absent,
    never half-written. An absent or empty ``path`` is taken over; an existing non-empty
    folder only with ``replace=True``: it is swapped out in one rename and removed after.
    On an exception the new folder is removed and ``path`` is left as it was. The folder
    gets the usual permissions (0777 less the umask). ``tag`` names the temporary folder
    (``.NAME.TAG-*``), so that one left by a killed process says what made it.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise NotARegularFileError(f"{path}: exists and is not a folder")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.{tag}-", dir=path.parent))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~current_umask())
        if path.is_dir() and any(path.iterdir()):
            if not replace:
                raise FileExistsError(f"{path}: exists and is not empty")
            old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old-", dir=path.parent))
            os.replace(path, old / "d")
            os.replace(tmp, path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            if path.is_dir():
                path.rmdir()
            os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
