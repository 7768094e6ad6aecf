"""The application's outputs: checked before any work, written like every output of the toolkit.

Every file goes through ``recordings.files`` (a temporary file beside the destination, mode
0644, renamed onto the name only when complete), so an interrupted run leaves no half-written
file and a lab can share its results. JSON and text outputs use
``recordings.files.write_text_atomic`` directly; this module adds the CSV tables.

Every output of every command is checked with :func:`check_output_file` or
:func:`check_output_dir` before the command runs (``wristshock.cli.check_files``, for each
option declared with the type ``wristshock.options.OutputFile``): an output that cannot be
written (a directory where a file is asked for, a file where a folder is, a folder the user may
not write in) is refused at once, naming the option and the output, rather than after minutes
of work and by the temporary file's name. The errors are ``OSError`` subclasses
(``IsADirectoryError``, ``NotADirectoryError``, ``PermissionError``) whose ``filename`` is the
output.
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

import pandas as pd

from recordings.files import atomic_path


def _existing_ancestor(path: Path) -> Path:
    """``path`` itself or its nearest ancestor that exists (outputs create missing folders)."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _probe_writable(folder: Path, path: Path, option: str) -> None:
    """Create and drop an unnamed file in ``folder``: the one test that also holds for root,
    read-only mounts and ACLs (``os.access`` says yes to root on a folder it cannot write)."""
    if not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"{option}: {folder} is a file, not a folder, "
                                 "so nothing can be written under it; nothing was done", str(path))
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise PermissionError(exc.errno or errno.EACCES,
                              f"{option}: cannot write in the folder {folder} "
                              f"({exc.strerror or exc}); choose a writable folder; nothing was "
                              "done", str(path)) from None


def check_output_file(path: str | os.PathLike, option: str = "-o") -> Path:
    """Refuse, before any work, an output file that cannot be written; returns it as a Path.

    The rules: it is not an existing directory, its folder (or the nearest one that exists,
    since missing folders are created) is a folder, and a file can be created there.

    Parameters
    ----------
    path : str or os.PathLike
        The output file.
    option : str, optional
        The option that gave it, as the user spells it, for the messages (default ``-o``).

    Returns
    -------
    pathlib.Path
        ``path``; nothing is created.

    Raises
    ------
    IsADirectoryError
        ``path`` is an existing directory.
    NotADirectoryError
        Its nearest existing ancestor is a file.
    PermissionError
        No file can be created in that folder.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, f"{option} names an existing directory; give the "
                                "name of the file to write; nothing was done", str(path))
    _probe_writable(_existing_ancestor(path.parent), path, option)
    return path


def check_output_dir(path: str | os.PathLike, option: str) -> Path:
    """Refuse, before any work, an output folder that cannot be written; returns it as a Path.

    The rules: it is not an existing file, and files can be created in it (or in the nearest
    folder above it that exists, where it will be made).

    Parameters
    ----------
    path : str or os.PathLike
        The output folder.
    option : str
        The option that gave it, as the user spells it, for the messages.

    Returns
    -------
    pathlib.Path
        ``path``; nothing is created.

    Raises
    ------
    NotADirectoryError
        ``path`` or its nearest existing ancestor is a file.
    PermissionError
        No file can be created in that folder.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"{option} names an existing file, not a folder; "
                                 "give a folder for the files to write; nothing was done",
                                 str(path))
    _probe_writable(_existing_ancestor(path), path, option)
    return path


def write_csv(frame: pd.DataFrame, path: str | os.PathLike, *,
              float_format: str | None = None) -> Path:
    """``frame`` as CSV without its index (``float_format`` None: full precision).

    Parameters
    ----------
    frame : pandas.DataFrame
        The table.
    path : str or os.PathLike
        The file to write, through a temporary file and a rename (module notes); missing
        folders are created, an existing file is replaced.
    float_format : str, optional
        A ``%`` format of the floats, e.g. ``"%.6g"``; None: full precision.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format=float_format)
    return path


__all__ = ["check_output_dir", "check_output_file", "write_csv"]
