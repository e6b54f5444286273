"""Writing output files so that an interrupted run never leaves a half-written file in their place."""

from __future__ import annotations

import contextlib
import os
import tempfile
from typing import Iterator


@contextlib.contextmanager
def atomic_output(path: str, suffix: str = "") -> Iterator[str]:
    """Yield a temporary path beside ``path``; on success it becomes ``path``, on error it is removed.

    The file gets the permissions a newly created file would get (the process's umask), not the
    owner-only ones of a temporary file. ``suffix`` ends the temporary name, for writers that choose
    the format by the name (``numpy.savez`` adds ``.npz`` to a name without it).
    """
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    handle, partial = tempfile.mkstemp(suffix=suffix + ".partial", dir=directory)
    os.close(handle)
    try:
        yield partial
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(partial, 0o666 & ~umask)
        os.replace(partial, path)
    finally:
        if os.path.exists(partial):
            os.remove(partial)


def write_text_atomically(path: str, text: str) -> None:
    """``path`` holds ``text`` whole, on disk, or keeps what it held: a reader never sees half of it."""
    with atomic_output(path) as partial, open(partial, "w") as stream:
        stream.write(text)
        stream.flush()
        os.fsync(stream.fileno())


def not_an_npz_archive(path: str) -> str | None:
    """Why ``path`` cannot be a NumPy .npz archive from its first bytes (an empty file, other content),
    or None when it may be one; a file that cannot be opened is left to the reader to report."""
    try:
        with open(path, "rb") as stream:
            head = stream.read(4)
    except OSError:
        return None
    if not head:
        return "an empty file, not an .npz archive"
    if head != b"PK\x03\x04":  # every zip archive, so every .npz, begins so
        return f"not an .npz archive (it begins with {head!r})"
    return None
