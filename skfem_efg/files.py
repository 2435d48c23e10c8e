"""Writing files so that a crash never leaves a half-written one."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

_UMASK = os.umask(0o022)  # read the process umask once (os.umask only sets it) ...
os.umask(_UMASK)  # ... and put it back


def write_atomically(path: str | Path, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp)`` on a temporary name in the same folder, then
    rename it to ``path`` (atomic on POSIX); the temporary file is removed
    if ``write`` fails. The file gets the permissions a plain ``open`` would
    give (0666 minus the umask, not mkstemp's 0600). Returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


class OutputFolderError(OSError):
    """An output folder that cannot be created or written."""


def check_folder(folder: str | Path) -> Path:
    """Create ``folder`` if needed and check that files can be written in
    it; :class:`OutputFolderError` naming the folder and the reason."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".write-test.")
        os.close(fd)
        os.unlink(tmp)
    except OSError as err:
        raise OutputFolderError(f"cannot write to the output folder {str(folder)!r}: "
                                f"{err.strerror or err}") from None
    return folder


def script_folder(folder: str | Path) -> Path:
    """:func:`check_folder` for example scripts: exit with the message
    (no traceback) when the folder cannot be written."""
    try:
        return check_folder(folder)
    except OutputFolderError as err:
        raise SystemExit(str(err)) from None


def write_csv(path: str | Path, header: list, rows) -> Path:
    """A CSV file (header row, then ``rows``), written atomically."""
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    w.writerows(rows)
    text = buf.getvalue()
    return write_atomically(path, lambda tmp: Path(tmp).write_text(text))
