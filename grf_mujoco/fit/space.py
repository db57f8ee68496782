"""The parameters a fit moves: which, within what bounds, scaled how.

Defaults, fixed here (``docs/fitting.md`` says why):

* **Free** (:data:`DEFAULT_FREE`): the masses m1, m2, m3 (m4 is the rest of
  the runner's mass, so the model's BW stays the runner's), the springs
  k1-k4, the sole's Cole coefficients a, b, c and the touchdown velocities
  v1, v3, v4.  Those set the impact peak's time (the foot and shank on the
  sole: m1, m2, k2, a, b, c), its height (v1), and the active peak's time and
  height (the body on the leg: m3, k1, k3, k4, v3, v4).  The running speed
  (v0) is measured, not fitted.
* **Bounds** (:func:`default_bounds`, user units): a running human's, tighter
  than the plausible ranges of :data:`grf_mujoco.params.PARAMETERS` (and
  inside them: a test checks); the masses as shares of the runner's mass.
  A parameter without an entry here has its plausible range.
* **Scaling**: the solver sees z = x / ref with ref = |start value| (the
  bound's magnitude when the start is 0), so every z starts near one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from grf_mujoco.errors import ParameterError
from grf_mujoco.params import LEG_ROTATION_INPUTS, PARAMETERS, Params, make_params

MASSES = ("m1", "m2", "m3", "m4")
DEFAULT_FREE = ("m1", "m2", "m3", "k1", "k2", "k3", "k4", "a", "b", "c", "v1", "v3", "v4")
#: bounds as shares of the runner's mass
MASS_SHARES = {"m1": (0.01, 0.12), "m2": (0.02, 0.20), "m3": (0.05, 0.40), "m4": (0.30, 0.90)}
#: bounds in user units (PARAMETERS[...].unit)
BOUNDS = {
    "k1": (1e3, 3e5), "k2": (1e3, 3e5), "k3": (1e3, 3e5), "k4": (1e3, 3e5), "k5": (0.0, 3e5),
    "c1": (0.0, 5e3), "c2": (0.0, 5e3), "c4": (0.0, 5e3), "ka": (0.0, 40.0), "kk": (0.0, 40.0),
    "Ac": (0.5, 10.0), "a": (1e4, 1e7), "b": (0.8, 2.5), "c": (1e2, 1e6), "d": (0.3, 2.0),
    "e": (0.5, 2.0), "v1": (-4.0, -0.05), "v2": (-4.0, 0.0), "v3": (-4.0, 0.0), "v4": (-4.0, 0.0),
    "theta0": (0.0, 30.0), "omega0": (-600.0, 0.0), "v0": (0.5, 12.5), "I_shank": (0.05, 1.0),
}


def default_bounds(name: str, mass_kg: float) -> tuple[float, float]:
    """The default (low, high) of one parameter in user units."""
    if name in MASS_SHARES:
        lo, hi = MASS_SHARES[name]
        return lo * mass_kg, hi * mass_kg
    return BOUNDS.get(name, PARAMETERS[name].plausible)


def check_bound(name: str, lo: float, hi: float, *, allow_unphysical: bool = False) -> None:
    """Refuse, in one line, a bound the parameter cannot take (or, by default, an implausible one)."""
    unit = PARAMETERS[name].unit
    where = f"bounds {name} = {lo:g}:{hi:g} {unit}"
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"{where}: needs finite low < high")
    for value in (lo, hi):
        try:
            make_params(overrides={name: value})
        except ParameterError as exc:
            raise ParameterError(f"{where}: outside the accepted range ({exc})") from None
    p_lo, p_hi = PARAMETERS[name].plausible
    if not allow_unphysical and (lo < p_lo or hi > p_hi):
        raise ParameterError(f"{where}: outside the plausible range {p_lo:g}..{p_hi:g} {unit} "
                             "(allow_unphysical=True / --allow-unphysical fits beyond it)")


@dataclass(frozen=True)
class Space:
    """Free parameters, their bounds (user units) and scaling, around a start.

    ``start`` is the complete parameter set the fit starts from and keeps for
    every parameter not free; ``mass_kg`` the runner's.
    """

    start: Params
    names: tuple[str, ...]
    lo: np.ndarray  # (n,), user units
    hi: np.ndarray
    ref: np.ndarray  # (n,) > 0: z = x / ref
    mass_kg: float

    @property
    def x0(self) -> np.ndarray:
        """The free parameters' start values (user units), clipped into the bounds, shape (n,)."""
        user = self.start.user_values()
        return np.clip([user[n] for n in self.names], self.lo, self.hi)

    @property
    def z_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lo / self.ref, self.hi / self.ref

    def params_at(self, z: np.ndarray) -> Params:
        """The complete Params at scaled point ``z``, shape (n,); m4 the rest of the mass unless free."""
        user = {k: v for k, v in self.start.user_values().items() if v is not None}
        user.update({n: float(v) for n, v in zip(self.names, np.asarray(z) * self.ref)})
        if "m4" not in self.names and any(m in self.names for m in MASSES):
            user["m4"] = self.mass_kg - user["m1"] - user["m2"] - user["m3"]
        if self.start.omega0 is None:
            user.pop("omega0", None)
        return make_params(self.start.preset, self.start.sole, overrides=user)


def make_space(start: Params, *, model: str, mass_kg: float, free: Sequence[str] | None = None,
               bounds: Mapping[str, tuple[float, float]] | None = None,
               allow_unphysical: bool = False) -> Space:
    """The :class:`Space` of a fit (defaults: :data:`DEFAULT_FREE`, :func:`default_bounds`)."""
    names = tuple(DEFAULT_FREE if free is None else free)
    _check_free(names, model)
    bounds = dict(bounds or {})
    for name in bounds:
        if name not in names:
            raise ParameterError(f"bounds {name}: {name!r} is not a free parameter (free: "
                                 f"{', '.join(names)})")
    lo, hi = [], []
    for name in names:
        b = bounds.get(name, default_bounds(name, mass_kg))
        check_bound(name, float(b[0]), float(b[1]), allow_unphysical=allow_unphysical)
        lo.append(float(b[0]))
        hi.append(float(b[1]))
    user = start.user_values()
    ref = [abs(user[n]) if user[n] else max(abs(a), abs(b)) for n, a, b in zip(names, lo, hi)]
    return Space(start=start, names=names, lo=np.array(lo), hi=np.array(hi), ref=np.array(ref),
                 mass_kg=float(mass_kg))


def _check_free(names: tuple[str, ...], model: str) -> None:
    if not names:
        raise ParameterError("free = (): name at least one parameter to fit")
    for name in names:
        if name not in PARAMETERS:
            raise ParameterError(f"free {name!r}: unknown parameter; valid: {' '.join(PARAMETERS)}")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"free {twice[0]}: given twice")
    if model == "4dof":
        ignored = [n for n in names if n in LEG_ROTATION_INPUTS + ("I_shank", "R2", "R3", "R4",
                                                                   "ka", "kk")]
        if ignored:
            raise ParameterError(f"free {ignored[0]}: the 4-DOF model has no leg rotation, so it "
                                 "cannot fit it; use model 5dof or drop it")
