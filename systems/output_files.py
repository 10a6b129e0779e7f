"""The one way this package writes an output file (JSON, text, HTML, SVG, PNG).

A file is written to a temporary file beside it and renamed over the path, so that a
reader never sees it half-written and an interrupted run leaves the old file (or none).
Renaming replaces a symlink at the path by the new file: the link's target is never
written through. A directory at the path, or a path whose folder cannot be made, raises
``OutputError`` (one line) before anything is written.
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile


class OutputError(Exception):
    """An output path that cannot be written: one line naming the path."""


def check_output_path(path: str) -> str:
    """The absolute form of ``path``, if a file can be written there; raises OutputError
    otherwise. Commands call it before their work, so that a bad path fails at once."""
    if not isinstance(path, str) or not path.strip():
        raise OutputError(f"{path!r}: an output path must not be empty")
    if path.endswith(("/", os.sep)):
        raise OutputError(f"{path}: names a folder, not a file")
    full = os.path.abspath(path)
    if os.path.isdir(full) and not os.path.islink(full):
        raise OutputError(f"{path}: is a directory")
    if os.path.exists(full) and not os.path.isfile(full):
        # a device (/dev/null), a FIFO, a socket: renaming over it would replace it
        raise OutputError(f"{path}: is not a regular file")
    if len(os.path.basename(full).encode()) > 255:
        raise OutputError(f"{path}: the file name is longer than 255 bytes")
    folder = os.path.dirname(full)
    parent = folder
    while not os.path.exists(parent):
        if os.path.islink(parent):
            raise OutputError(f"{path}: {parent} is a broken symlink")
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise OutputError(f"{path}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: {parent} is not writable")
    try:   # permissions are not the whole story (/proc, a read-only mount, a full disk)
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as e:
        raise OutputError(f"{path}: cannot write in {parent}: {e.strerror or e}") from None
    return full


@contextlib.contextmanager
def atomic_path(path: str, suffix: str = ""):
    """Yield a temporary path in ``path``'s folder to write to (e.g. with savefig); on a
    clean exit it replaces ``path``, on an exception it is removed."""
    full = check_output_path(path)
    folder = os.path.dirname(full)
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{path}: cannot make {folder}: {e.strerror or e}") from None
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".", suffix=suffix or ".tmp")
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private
        os.replace(tmp, full)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str, text: str) -> None:
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def write_json(path: str, data) -> None:
    """JSON with one-space indents and a final newline; NaN and infinities are refused
    (they are not JSON)."""
    write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def save_figure(fig, path: str, **savefig_args) -> None:
    """A matplotlib figure, in the format of ``path``'s extension."""
    ext = os.path.splitext(path)[1]
    with atomic_path(path, suffix=ext) as tmp:
        fig.savefig(tmp, **savefig_args)
