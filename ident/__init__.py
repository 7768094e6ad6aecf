"""ident: modal parameters from hammer tests with a global rational-fraction polynomial fit.

The steps, one module each: ``hits`` (find and check hammer hits) -> ``frf`` (windows, H1/H2,
coherence) -> ``rfp`` (global rational-fraction polynomial poles) -> ``stabilization``
(diagram over orders, automatic selection) -> ``constants`` (modal constants with the poles
fixed) -> ``uncertainty`` (bootstrap intervals) -> ``model`` (the ModalModel, MODEL.json);
``identify`` runs them all, ``uff`` reads and writes UFF 58/55, ``plot`` draws the figures.
"""

from ident.model import FORMAT, ModalModel, ModelError
from ident.constants import ConstantsFit, fit_constants
from ident.frf import FRFSet, exponential_window, force_window
from ident.hits import HitSettings, find_hits
from ident.identify import IdentError, IdentResult, identify, identify_detailed
from ident.rfp import RFP, RFPError
from ident.stabilization import mac, mac_matrix

__all__ = ["FORMAT", "ModalModel", "ModelError", "ConstantsFit", "fit_constants", "FRFSet",
           "exponential_window", "force_window", "HitSettings", "find_hits", "IdentError",
           "IdentResult", "identify", "identify_detailed", "RFP", "RFPError", "mac",
           "mac_matrix"]
