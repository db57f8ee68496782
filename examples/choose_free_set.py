"""Choose the default free set of a fit by Jacobian subset selection (docs/fitting.md).

Start from every parameter a fit could move under the flight touchdown law;
fit (one start, the default priors); at the fit take the data Jacobian's
weakest direction (its smallest singular vector) and drop the parameter
that loads it most (Golub, Klema & Stewart 1976: subset selection); refit;
stop when every free parameter's 95 % Jacobian interval is within 25 % of
its value (the :mod:`grf_mujoco.fit.identify` rule).  Prints each step:
the set, its RMSE on the shipped trial, the condition number, the widest
interval.

    python examples/choose_free_set.py
"""

from __future__ import annotations

import numpy as np

import grf_mujoco
from grf_mujoco.fit.identify import RANGE_TOLERANCE, Z95
from grf_mujoco.forceplate import load_stances, shipped_trial

CANDIDATES = (
    "m1",
    "m2",
    "m3",
    "k1",
    "k2",
    "k3",
    "k4",
    "c1",
    "c2",
    "c4",
    "a",
    "b",
    "c",
    "kappa_body",
    "kappa_foot",
)


def main() -> None:
    stances = load_stances(shipped_trial(), mass_kg=69.0)
    free = list(CANDIDATES)
    print("| free set | RMSE (BW) | condition | widest 95 % interval | dropped |")
    print("|---|---|---|---|---|")
    while free:
        fr = grf_mujoco.fit(stances, mass_kg=69.0, free=free, starts=1)
        values = np.array(list(fr.values.values()))
        rel = Z95 * fr.stderr / np.abs(values)
        widest = int(np.argmax(rel))
        weakest = fr.identifiability.weakest
        drop = max(weakest, key=lambda n: abs(weakest[n]))
        done = bool(np.all(rel <= RANGE_TOLERANCE))
        print(
            f"| {' '.join(free)} | {fr.rmse_bw:.4f} | {fr.condition:.2g} | "
            f"{free[widest]} ±{rel[widest]:.0%} | {'(all narrow: stop)' if done else drop} |",
            flush=True,
        )
        if done:
            break
        free.remove(drop)


if __name__ == "__main__":
    main()
