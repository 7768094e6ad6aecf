"""Robust statistics that the reduction and the validation share.

:func:`robust_sd` is the standard deviation that the median absolute deviation estimates for
normal data: ``1.4826 * median(|x - median(x)|)``, the constant rounded as the robust-statistics
literature quotes it (the exact factor is 1 / Phi^-1(3/4) = 1.482602...). It is scipy's
``median_abs_deviation``, with that scale.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import median_abs_deviation

#: MAD over this is the standard deviation of normal data (rounded as usually quoted)
MAD_TO_SD = 1.4826


def robust_sd(x) -> float:
    """The robust standard deviation of ``x`` (module notes); NaN for an empty array.

    Parameters
    ----------
    x : array_like
        The values, of any shape (taken as one flat sample); a NaN among them makes the
        result NaN.

    Returns
    -------
    float
        ``1.4826 * median(|x - median(x)|)``, in the unit of ``x``; NaN when ``x`` is empty.
    """
    x = np.asarray(x, float)
    if x.size == 0:
        return float("nan")
    return float(MAD_TO_SD * median_abs_deviation(x, axis=None))


__all__ = ["MAD_TO_SD", "robust_sd"]
