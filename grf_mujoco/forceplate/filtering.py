"""Low-pass filtering of a force record, before its landmarks are read.

The method is the zero-lag Butterworth filter of Winter, D. A. (2009),
*Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley: a
2nd-order Butterworth low-pass applied forward and then backward over the
record, so that the phase shifts of the two passes cancel.  The effective
response is 4th order with zero lag; its gain is the single pass's squared,
-6 dB at the cut-off instead of -3 dB (the cut-off named here is the single
pass's; no correction for the second pass is applied).

50 Hz is the project's default for running vertical GRF: low enough to
remove plate noise and the wiggles it puts on the rise, high enough to keep
the impact peak, whose rise lasts ~20-40 ms.  The whole record is filtered
before stances are cut from it (:mod:`.ensemble`), so touchdown is far from
the filter's edges.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import butter, sosfiltfilt

from grf_mujoco.checks import check_number, fmt
from grf_mujoco.errors import ParameterError

DEFAULT_CUTOFF_HZ = 50.0
ORDER = 2  # per pass; forward-backward doubles it


def check_cutoff(cutoff_hz: float, *, rate_hz: float) -> float:
    """``cutoff_hz`` as float if 0 < cutoff < rate/2 (the Nyquist frequency), else an error."""
    rate_hz = check_number("rate", rate_hz, "Hz")
    nyquist = rate_hz / 2.0
    ok = (
        not isinstance(cutoff_hz, bool)
        and isinstance(cutoff_hz, (int, float))
        and math.isfinite(cutoff_hz)
        and 0.0 < cutoff_hz < nyquist
    )
    if not ok:
        raise ParameterError(
            f"cutoff = {fmt(cutoff_hz)} Hz: must be > 0 and below the Nyquist "
            f"frequency {nyquist:g} Hz (rate {rate_hz:g} Hz)"
        )
    return float(cutoff_hz)


def lowpass(
    force: np.ndarray, *, rate_hz: float, cutoff_hz: float = DEFAULT_CUTOFF_HZ
) -> np.ndarray:
    """``force`` low-passed at ``cutoff_hz`` with zero lag (module text: the method).

    Args:
      force: a uniformly sampled signal (any unit), shape (n,).
      rate_hz: its sampling rate (Hz).
      cutoff_hz: the cut-off (Hz), 0 < cutoff < rate_hz / 2.

    Returns:
      the filtered signal, shape (n,).

    Raises:
      ParameterError: a bad rate or cut-off, or a record too short to filter.
    """
    cutoff_hz = check_cutoff(cutoff_hz, rate_hz=rate_hz)
    y = np.asarray(force, dtype=float)
    if y.ndim != 1:
        raise ParameterError(f"force: shape {y.shape}; expected one dimension (n,)")
    sos = butter(ORDER, cutoff_hz, btype="low", fs=rate_hz, output="sos")
    padlen = 3 * (2 * sos.shape[0] + 1)  # sosfiltfilt's default edge padding
    if y.size <= padlen:
        raise ParameterError(f"force: {y.size} samples; the filter needs more than {padlen}")
    return sosfiltfilt(sos, y)
