"""The sample rate from a sampling period written with limited precision.

DAQ files often store the period, not the rate, and round it: LabVIEW writes ``Delta_X``
0.000977 for 1024 Hz (1/1024 s = 0.0009765625 s), UFF 58 headers write 1.52588E-05 for
65,536 Hz. Taking 1/period literally gives 1023.54 Hz and 65,536.07 Hz, and a clock that is
off by 0.05 % drifts by 4 ms over a 8 s record: enough to put a modal frequency in the wrong
place. The rule here:

1. the period is known to within half a unit of its last written digit;
2. if 1/period is a whole number of hertz, it is the rate;
3. else, of the whole numbers of hertz whose period falls within that tolerance and that
   are within 0.1 % of 1/period, take the "roundest": a power of two first, then the one
   with the fewest significant digits, then the one nearest 1/period;
4. if there is no whole number within the tolerance, 1/period is kept unrounded.

The caller reports what happened (``rate_note``) whenever 2 does not hold, and the user may
always give the rate explicitly.
"""

from __future__ import annotations

import math
from decimal import Decimal, InvalidOperation

# Rounding may move the rate by at most this fraction. A period written with so few digits
# that a larger move fits its precision (0.00098 s could be 1016 to 1025 Hz) leaves the
# choice to a guess: 1/period is kept and the user is told to give the rate.
_MAX_RELATIVE_CHANGE = 1e-3


def half_ulp_of_text(text: str) -> float:
    """Half a unit of the last written digit of a decimal number: ``0.000977`` -> 5e-7."""
    try:
        exponent = Decimal(text.strip().replace(",", ".")).as_tuple().exponent
    except InvalidOperation as exc:
        raise ValueError(f"not a decimal number: {text!r}") from exc
    if not isinstance(exponent, int):  # NaN, Infinity
        raise ValueError(f"not a finite decimal number: {text!r}")
    return 0.5 * 10.0 ** exponent


def half_ulp_of_float(value: float) -> float:
    """As :func:`half_ulp_of_text` for a float parsed from text (its shortest repr)."""
    return half_ulp_of_text(repr(float(value)))


def _significant_digits(n: int) -> int:
    return len(str(n).rstrip("0"))


def _is_power_of_two(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def rate_from_period(period_s: float, period_tol_s: float) -> tuple[float, str | None]:
    """The sample rate (Hz) for a period known to +- ``period_tol_s``, and a note saying how
    it was derived (None when 1/period was taken as it is). See the module docstring.

    Raises ValueError for a period that is not positive and finite.
    """
    period_s = float(period_s)
    if not (math.isfinite(period_s) and period_s > 0):
        raise ValueError(f"sampling period must be positive and finite, got {period_s!r} s")
    raw_hz = 1.0 / period_s
    if abs(raw_hz - round(raw_hz)) <= 1e-9 * raw_hz:
        return float(round(raw_hz)), None
    tol = max(float(period_tol_s), 0.0)
    lo_hz = 1.0 / (period_s + tol)
    hi_hz = 1.0 / (period_s - tol) if period_s > tol else math.inf
    first = max(math.ceil(lo_hz), math.ceil(raw_hz * (1 - _MAX_RELATIVE_CHANGE)), 1)
    last = min(hi_hz, raw_hz * (1 + _MAX_RELATIVE_CHANGE))
    candidates = list(range(first, math.floor(last) + 1))
    if not candidates:
        return raw_hz, (f"period {period_s!r} s gives {raw_hz:.9g} Hz; no whole rate within "
                        f"0.1 % lies within the precision the period is written with "
                        f"(+-{tol:.3g} s), kept unrounded")
    best = min(candidates, key=lambda n: (0 if _is_power_of_two(n) else _significant_digits(n),
                                          abs(n - raw_hz)))
    if len(candidates) == 1:
        why = "the only whole rate"
    elif _is_power_of_two(best):
        why = "a power of two and the roundest whole rate"
    else:
        why = "the roundest whole rate"
    return float(best), (f"period {period_s!r} s gives {raw_hz:.9g} Hz; taken as {best} Hz, "
                         f"{why} whose period rounds to the value written (+-{tol:.3g} s)")
