"""The model's defaults, in one home that the library and the command line both read.

Sources in docs/physics.rst section 2 (the table of defaults). The names are the Python knobs of
``predict.predict_stroke`` and of ``predict.Predictor``; FIT.json stores the hand-held
multiplier under the key ``hand_held_multiplier`` (the file format's name for the same knob).
"""

from __future__ import annotations

from predict.methods import Method

#: the modal methods (``predict.predict_strokes``): the paper's equation 2 as written, and the
#: exact modal convolution
MODAL_METHODS = (Method.KAWAZOE.value, Method.CONVOLUTION.value)
#: the predictor's methods: the modal ones, the convolution with the hand-arm transmissions
#: identified from a session's strokes, and the racket coupled to a player's substructure
#: (``predict.Predictor``)
METHODS = (*MODAL_METHODS, Method.HANDARM.value, Method.PLAYER.value)
#: the method that validates best (held-out, README "Which method"): the default wherever a
#: fit with hand-arm models is given (``predict --fit``, ``sweep --fit``, the report)
PREDICT_METHOD = Method.HANDARM.value
#: the default without hand-arm models (a racket with no strokes measured), and the method of
#: ``predict_stroke``: the best of the modal methods held out (README "Which method")
MODAL_METHOD = Method.CONVOLUTION.value
#: the modal method the damping multipliers are fitted for (``fit-damping``, the demo, the
#: report); the fit then identifies the hand-arm models on top of it
FIT_METHOD = Method.CONVOLUTION.value

#: the signals a stroke has and a prediction gives, in the order they are reported: the grip
#: accelerometer, and the wrist and the elbow sensors (a model may lack the elbow)
SIGNALS = ("grip", "wrist", "elbow")

#: the arm's equivalent mass at the grip axis, kg (Kawazoe's reduced-mass figures)
ARM_MASS_KG = 1.0
#: hand-held damping over the modal test's (the paper: about 2.5)
HAND_MULTIPLIER = 2.5
#: damping at the wrist over that at the grip (the paper: about 3)
WRIST_MULTIPLIER = 3.0
#: a gain on the predicted wrist signal (1: the paper's model has none)
WRIST_GAIN = 1.0
#: a scale on every modal frequency (1: as identified)
FREQUENCY_SCALE = 1.0
#: the wrist's transmission phase, degrees (0: the paper's model has none)
WRIST_PHASE_DEG = 0.0

#: the predictor's clock: sample rate and window length of a predicted stroke
FS_HZ = 51200.0
N_SAMPLES = 2048
#: the window of a ``handarm`` prediction when none is given, s (the measured strokes' 100 ms
#: after the impact: the hand and the arm ring longer than the racket's modes)
HANDARM_WINDOW_S = 0.105
#: the clock of a ``player`` prediction when none is given, Hz: its content lies in the modal
#: model's band (up to about 1.2 kHz) and the arm's, so ten times that is ample for peaks
PLAYER_FS_HZ = 12800.0


#: the method with a player's substructure (PLAYER.json): the racket coupled to it
PLAYER_METHOD = Method.PLAYER.value


def default_method(has_hand_arm: bool, has_player: bool = False) -> str:
    """The default method: ``PLAYER_METHOD`` with a player, else ``PREDICT_METHOD`` with
    hand-arm models, else ``MODAL_METHOD``.

    Parameters
    ----------
    has_hand_arm : bool
        Whether hand-arm models (a fit's) are at hand.
    has_player : bool, optional
        Whether a player's substructure (PLAYER.json) is at hand; it takes precedence.

    Returns
    -------
    str
        ``"player"``, ``"handarm"`` or ``"convolution"``.
    """
    if has_player:
        return PLAYER_METHOD
    return PREDICT_METHOD if has_hand_arm else MODAL_METHOD
