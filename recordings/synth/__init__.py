"""The virtual lab: a simulated racket and player that make the sample recordings.

It stands in for a real racket and a real player, so it is more detailed than the predictor
and independent of it: it never imports ``ident`` or ``predict`` (a test checks).

Modules, one step each:

- :mod:`~recordings.synth.catalogue`: Tables 1-3 of the paper (its own copy).
- :mod:`~recordings.synth.fe_model`: the 1-D finite-element racket (bending, torsion, string
  bed), tuned to Table 1 and Tables 2-3; the modal model that the rest uses.
- :mod:`~recordings.synth.modal_response`: exact responses of a modal model to half-sine pulses.
- :mod:`~recordings.synth.daq`: noise, anti-alias filter, decimation, clipping, 24-bit steps.
- :mod:`~recordings.synth.hammer`: the roving-hammer test on elastic cords, with faults.
- :mod:`~recordings.synth.contact`: the hysteretic ball/string contact (clamped-head tuning).
- :mod:`~recordings.synth.strokes`: ball + racket + hand + arm in the time domain.
- :mod:`~recordings.synth.session`: a session's channels, events and truth; writing both files.

Entry points: ``wristshock recordings synth`` (wristshock/commands_synth.py) and
:func:`recordings.synth.session.make_session` / :func:`~recordings.synth.session.write_session`.
The ground truth goes only to ``X.truth.json`` beside each recording; only tests read it.
"""
