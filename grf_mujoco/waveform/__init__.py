"""Whole-stance vertical GRF waveforms from stride timing: the two-mass model.

:mod:`.two_mass` is the waveform of Clark, Ryan & Weyand (2017, J Exp Biol
220:247–258) from contact time, aerial time and the lower limb's impact
(:class:`TwoMass`); :mod:`.fit` fits the impact to a force-only record
(:func:`fit_impact`) so that it predicts other strides from their timing;
:mod:`.scores` holds R² and RMSE.  docs/two-mass.md: the equations, what
was checked against the paper, and the shipped trial's numbers.
"""

from __future__ import annotations

from grf_mujoco.waveform.fit import (
    DT_BOUNDS_S,
    DV_BOUNDS_MS,
    RISING_EDGE_FRACTION,
    TwoMassFit,
    fit_impact,
)
from grf_mujoco.waveform.scores import r2, rmse
from grf_mujoco.waveform.two_mass import M1_SHARE, TwoMass, bell

__all__ = [
    "DT_BOUNDS_S",
    "DV_BOUNDS_MS",
    "M1_SHARE",
    "RISING_EDGE_FRACTION",
    "TwoMass",
    "TwoMassFit",
    "bell",
    "fit_impact",
    "r2",
    "rmse",
]
