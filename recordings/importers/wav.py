"""WAV files (``.wav``, RIFF WAVE): the recordings of sound-card DAQs.

Parsing is ``scipy.io.wavfile.read`` (PCM integers of 8 to 64 bits, IEEE float of 32 or 64
bits, ``WAVE_FORMAT_EXTENSIBLE``); this module writes no parser of its own. It adds what a
measurement needs on top:

- the channels as columns ``ch0``, ``ch1``, ... (0-based, in the file's order), with no unit
  label: a WAV file states none, so the unit of each column must be given (``--unit`` or the
  UNIT of ``--channel``) and its calibration with ``--scale``;
- the numbers are fractions of the WAV's full scale, as audio tools read them: integer PCM
  divided by 2^(bits-1) (8-bit PCM, which is unsigned, less its midpoint 128 first), float
  WAV as written. ``--scale COLUMN=FACTOR`` is then the column's unit per full scale (the
  sound card's range after its sensor's sensitivity), the same for an int16 and a float32
  file of one card;
- an integer file's full scale is the converter's, known exactly (the largest code, so that
  a clipped sample counts as an overload at either end); a float file's is not stated (a
  float may exceed 1) and is estimated unless given;
- the rate is the header's (a whole number of hertz);
- a header that claims more data than the file holds (a recording cut short: scipy's
  ``WavFileWarning``) is read as far as the data go, with a note; so is any other warning of
  the reader (a chunk it skips).
"""

from __future__ import annotations

import warnings
import wave
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.io import wavfile

from recordings.importers._source import (
    ImportFileError,
    SourceColumn,
    SourceData,
    check_finite,
    check_readable,
)

#: the first four bytes of the RIFF containers scipy reads, and the form type at bytes 8..12
RIFF_MAGICS = (b"RIFF", b"RIFX", b"RF64")
WAVE_FORM = b"WAVE"


def is_wav(head: bytes) -> bool:
    """Whether a file's first bytes are those of a WAV file.

    Parameters
    ----------
    head : bytes
        The file's first bytes (at least 12 for a True answer).

    Returns
    -------
    bool
        True when bytes 0 to 4 are one of :data:`RIFF_MAGICS` and bytes 8 to 12 are
        ``WAVE``.
    """
    return head[:4] in RIFF_MAGICS and head[8:12] == WAVE_FORM


def _pcm_bits(path: Path, container_bits: int) -> int:
    """The bits of an integer WAV's samples: the header's sample width as the standard
    library's ``wave`` reads it (24-bit samples come from scipy left-justified in 32 bits),
    else (a header ``wave`` does not read, such as WAVE_FORMAT_EXTENSIBLE) the container's."""
    try:
        with wave.open(str(path), "rb") as w:
            return 8 * w.getsampwidth()
    except (wave.Error, EOFError, OSError):
        return container_bits


class _Normalized(NamedTuple):
    """A WAV file's samples as fractions of full scale."""

    values: np.ndarray
    full_scale: float | None  # the largest positive code as a fraction (None for float data)
    encoding: str             # how the file stores its numbers
    how: str                  # how they were made fractions of full scale


def _normalized(path: Path, data: np.ndarray) -> _Normalized:
    """The samples as fractions of full scale (:class:`_Normalized`)."""
    kind = data.dtype.kind
    if kind == "f":
        encoding = f"IEEE float{8 * data.dtype.itemsize}"
        return _Normalized(data.astype(np.float64), None, encoding, "as written")
    container = 8 * data.dtype.itemsize
    if kind == "u" and data.dtype.itemsize == 1:
        codes = data.astype(np.float64) - 128.0
        bits, how = 8, "the codes less their midpoint 128, divided by 2^7"
    elif kind == "i":
        codes = data.astype(np.float64)
        bits = _pcm_bits(path, container)
        how = f"the codes divided by 2^{bits - 1}"
    else:
        raise ImportFileError(path, f"WAV samples of type {data.dtype} are not understood")
    # the largest positive code, (2^(bits-1) - 1), as a fraction of full scale
    return _Normalized(codes / 2.0 ** (container - 1), 1.0 - 2.0 ** (1 - bits),
                       f"{bits}-bit integer PCM", how)


def read_wav(path) -> SourceData:
    """Read a WAV file into :class:`SourceData` (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    SourceData
        One column a channel (``ch0``, ``ch1`` ...; float64, integer PCM as fractions of
        full scale and float as written, no unit label) and the header's rate in Hz.

    Raises
    ------
    ImportFileError
        (A ValueError.) When the file is no WAV file scipy can read, holds no sample, or
        ends inside a sample frame.
    """
    path = check_readable(path)
    with open(path, "rb") as fh:
        head = fh.read(12)
    if not is_wav(head):
        raise ImportFileError(path, "not a WAV file (it does not start with RIFF....WAVE)")
    notes = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", wavfile.WavFileWarning)
        try:
            rate, data = wavfile.read(str(path), mmap=False)
        except ValueError as exc:
            text = str(exc)
            if "reshape" in text:
                raise ImportFileError(
                    path, "the data end inside a sample frame (the file was cut short?); "
                          f"the WAV reader says: {text}",
                    hint="cut the file to a whole number of frames, or record it again"
                ) from None
            raise ImportFileError(path, f"WAV file not understood ({text})") from None
    for w in caught:
        if issubclass(w.category, wavfile.WavFileWarning):
            message = str(w.message)
            if "EOF" in message or "prematurely" in message:
                notes.append(f"the WAV header claims more data than the file holds "
                             f"({message}); the samples up to the end of the file are read")
            else:
                notes.append(f"the WAV reader says: {message}")
        else:  # not the reader's own: pass it on as it came
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    data = np.asarray(data)
    if data.ndim == 1:
        data = data[:, None]
    if data.ndim != 2 or data.shape[0] == 0:
        raise ImportFileError(path, f"the WAV file holds no sample (data of shape {data.shape})")
    values, full_scale, encoding, how = _normalized(path, data)
    columns = []
    for k in range(values.shape[1]):
        name = f"ch{k}"
        check_finite(path, name, values[:, k], row_word="frame")
        columns.append(SourceColumn(
            name=name, values=values[:, k], unit_label=None,
            unit_origin="a WAV file (it states no unit)",
            description=f"WAV channel {k} ({encoding})", full_scale=full_scale,
            full_scale_origin=None if full_scale is None
            else f"the {encoding} converter's largest code"))
    if full_scale is not None:
        notes.append(f"{encoding}: the numbers are fractions of the WAV's full scale ({how}); "
                     "--scale COLUMN=FACTOR gives the column's unit per full scale")
    else:
        notes.append(f"{encoding}: the numbers are as written (a sound card writes fractions "
                     "of its full scale); --scale COLUMN=FACTOR gives the column's unit per "
                     "unit of the file")
    detail = f"WAV, {encoding}, {values.shape[1]} channel(s), {int(rate)} Hz"
    return SourceData(path=Path(path), format="wav", format_detail=detail,
                      columns=tuple(columns), fs_hz=float(rate), notes=tuple(notes))
