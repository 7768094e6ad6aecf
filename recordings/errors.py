"""The one error type of the recordings package.

A :class:`RecordingError` names the file, the record and the rule that the file breaks, so
that a user who meets it knows where to look; its fields carry the same facts for programs.
"""

from __future__ import annotations

from dataclasses import dataclass

SALVAGE_HINT = (
    "to recover its complete chunks use `wristshock recordings salvage {path} -o OUT` "
    "or recordings.read(path, salvage=True)"
)


class RecordingError(ValueError):
    """A recording that breaks the format ``wristshock-daq/1`` (or cannot be read at all).

    Parameters
    ----------
    path : str
        The file.
    record : str
        The record (``metadata 'session'``, ``channel /daq/grip``, ``chunk at byte 1234`` ...).
    rule : str
        The rule that is broken, in words.
    value : object, optional
        The offending value; shown with ``got ...`` when given.
    hint : str, optional
        What the user can do about it (for example how to salvage a truncated file).
    """

    def __init__(self, path, record: str, rule: str, value=None, hint: str | None = None):
        self.path = str(path)
        self.record = record
        self.rule = rule
        self.value = value
        self.hint = hint
        super().__init__(self._message())

    def __reduce__(self):
        # pickled errors (from a worker process) are rebuilt from their fields
        return (type(self), (self.path, self.record, self.rule, self.value, self.hint))

    def _message(self) -> str:
        text = f"{self.path}: {self.record}: {self.rule}"
        if self.value is not None:
            text += f" (got {self.value!r})"
        if self.hint:
            text += f"; {self.hint}"
        return text


@dataclass(frozen=True)
class Violation:
    """One broken rule, found while checking a recording (see :func:`recordings.check`)."""

    record: str
    rule: str
    value: object = None

    def error(self, path) -> RecordingError:
        """The :class:`RecordingError` that reports this violation for file ``path``.

        Parameters
        ----------
        path : str or os.PathLike
            The file that breaks the rule.

        Returns
        -------
        RecordingError
            The error (not raised), with this violation's record, rule and value.
        """
        return RecordingError(path, self.record, self.rule, self.value)

    def describe(self) -> str:
        """One line: record, rule and value."""
        text = f"{self.record}: {self.rule}"
        if self.value is not None:
            text += f" (got {self.value!r})"
        return text
