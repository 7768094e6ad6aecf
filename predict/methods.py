"""The predictor's methods, one type for the four names.

A :class:`Method` is a ``str`` (``enum.StrEnum``), so that the command line, FIT.json,
VALIDATION.json and a user's script go on passing and storing the plain names; the library
compares against the members, never against the strings themselves (a test holds it to that).

- ``kawazoe``: the paper's equation 2 as written (every mode starts at t = 0, the force's
  spectrum at the mode's frequency sets its amplitude);
- ``convolution``: each mode driven by the force pulse exactly (the modal response);
- ``handarm``: the convolution at the grip, and the wrist and the elbow (and a grip
  correction) through hand-arm transmissions identified from a session's strokes;
- ``player``: the racket's free-free modes coupled to a player's hand-arm substructure
  (PLAYER.json) at the grip.
"""

from __future__ import annotations

from enum import StrEnum


class Method(StrEnum):
    """A predictor method (module notes); ``Method("handarm") is Method.HANDARM``."""

    KAWAZOE = "kawazoe"
    CONVOLUTION = "convolution"
    HANDARM = "handarm"
    PLAYER = "player"

    @property
    def is_modal(self) -> bool:
        """A method of the modal model alone (``kawazoe``, ``convolution``): no arm model."""
        return self in MODAL

    @property
    def has_arm_model(self) -> bool:
        """A method whose wrist and elbow come from an arm model (``handarm``, ``player``)."""
        return self in ARM_MODEL


#: the methods of the modal model alone, in the order the paper's comes first
MODAL = (Method.KAWAZOE, Method.CONVOLUTION)
#: the methods with an arm model
ARM_MODEL = (Method.HANDARM, Method.PLAYER)

__all__ = ["ARM_MODEL", "MODAL", "Method"]
