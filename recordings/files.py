"""Small file helpers that every layer uses: checksums, atomic writes, JSON output.

Outputs are written to a temporary file in the destination's folder and renamed onto the
final name only when complete, so an interrupted run never leaves a half-written file under
the final name (``os.replace`` is atomic within one file system).

Every output is made mode 0644 (:data:`OUTPUT_MODE`) whatever the process's umask: results
are meant to be shared with the rest of the lab, and a file whose mode depended on the
umask of whoever ran the demo would not be. (The recording writer's ``.partial`` and rename
are the file format's own mechanism, see :class:`recordings.Writer`; it uses the same mode.)
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

_BLOCK_BYTES = 1 << 20
#: the mode of every file the toolkit writes
OUTPUT_MODE = 0o644


def sha256_file(path: str | os.PathLike) -> str:
    """Hex SHA-256 of a file, read in blocks so memory stays flat.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    str
        The digest as 64 lower-case hexadecimal digits.
    """
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(_BLOCK_BYTES), b""):
            digest.update(block)
    return digest.hexdigest()


def refuse_directory(path: str | os.PathLike) -> None:
    """An output file name that is an existing directory is an error (before any work).

    Parameters
    ----------
    path : str or os.PathLike
        The output file's name.

    Raises
    ------
    IsADirectoryError
        When ``path`` is an existing directory.
    """
    if Path(path).is_dir():
        raise IsADirectoryError(f"{path} is a directory; give the name of the file to write")


@contextmanager
def atomic_path(path: str | os.PathLike, *, mode: int = OUTPUT_MODE) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds.

    The temporary name keeps the destination's suffix, so writers that choose a format from
    the name (matplotlib's ``savefig``, pyuff) still work. On an exception the temporary file
    is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str or os.PathLike
        The final file name; its folder is made if it is missing.
    mode : int, optional
        The permission bits the file gets, :data:`OUTPUT_MODE` (0644) by default.

    Yields
    ------
    pathlib.Path
        The temporary file (created empty) to write to.

    Raises
    ------
    IsADirectoryError
        When ``path`` is an existing directory.
    """
    path = Path(path)
    refuse_directory(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".partial{path.suffix}",
                                    dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, mode)  # mkstemp makes 0600; results are meant to be shared
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and a rename.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists).
    text : str
        The whole content.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path


def jsonable(value):
    """``value`` with everything turned into what :func:`json.dumps` writes as strict JSON.

    numpy scalars and arrays become Python numbers and (nested) lists, ``numpy.bool_`` a
    bool, tuples lists, mapping keys strings, and non-finite floats (NaN, inf) ``None``
    (JSON has no NaN: ``null`` is how the outputs say "not available"). Anything else is
    returned as it is (and :func:`json.dumps` refuses what it cannot write).

    Parameters
    ----------
    value : object
        Any value, nested dicts, lists and tuples included.

    Returns
    -------
    object
        A new value built of dicts, lists, str, int, float, bool and None (except for what
        is returned as it is); ``value`` is not changed.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    return value


def write_json_atomic(path: str | os.PathLike, value, *, indent: int | None = 1) -> Path:
    """Write ``jsonable(value)`` as strict JSON to ``path`` through a temporary file and a rename.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists).
    value : object
        What to write, first passed through :func:`jsonable`.
    indent : int or None, optional
        ``json.dumps``'s ``indent``: 1 by default; None writes one line.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    return write_text_atomic(path, json.dumps(jsonable(value), indent=indent, allow_nan=False))
