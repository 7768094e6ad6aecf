"""ident: modal parameters from hammer tests with a global rational-fraction polynomial fit.

The steps, one module each: ``hits`` (find and check hammer hits) -> ``frf`` (windows, H1/H2,
coherence) -> ``rfp`` (global rational-fraction polynomial poles, stabilization diagram) ->
``constants`` (modal constants with the poles fixed) -> ``model`` (the ModalModel, MODEL.json).
"""

from ident.model import FORMAT, ModalModel, ModelError

__all__ = ["FORMAT", "ModalModel", "ModelError"]
