"""The touchdown state a fit gives each trial: from its measured flight, or free.

``touchdown="flight"`` (the default) ties every trial's touchdown velocities
to that trial's measured aerial time t_a.  A body in ballistic flight lands
at the speed it took off with, v_b = g·t_a/2 downward (symmetric flight over
level ground); the law is

    v2 = v3 = v4 = −kappa_body · v_b,        v1 = −kappa_foot · v_b,

with the two ratios shared by every trial of a fit.  kappa_body = 1 is the
ballistic centre of mass.  The passive model has no push-off, so a fit can
ask for more downward momentum than the flight gives (kappa_body > 1): the
ratio says how much, and a prior (:mod:`.priors`) keeps it near physics.
The foot lands faster than the body (measured 1-3 m/s against the centre of
mass's 0.3-1 m/s), hence its own ratio.  At another speed the law gives the
touchdown state from that speed's aerial time, nothing else.

``touchdown="free"`` leaves v1..v4 to ``free`` and ``overrides`` (the fit of
earlier versions: a better fit of one trial, touchdown velocities that
are not a runner's).
"""

from __future__ import annotations

from dataclasses import dataclass

from grf_mujoco.errors import ParameterError
from grf_mujoco.params import G

TOUCHDOWN_LAWS = ("flight", "free")
DEFAULT_TOUCHDOWN = "flight"
#: the touchdown velocities the flight law sets
LAW_VELOCITIES = ("v1", "v2", "v3", "v4")


@dataclass(frozen=True)
class LawParameter:
    """A parameter of the touchdown law (no unit: a ratio to the ballistic speed)."""

    start: float
    bounds: tuple[float, float]
    doc: str


#: kappa_body's start is the shipped trial's fit (2.5 there); kappa_foot's the foot's 1-3 m/s
LAW_PARAMETERS = {
    "kappa_body": LawParameter(1.5, (0.5, 5.0), "body touchdown speed / (g·t_a/2)"),
    "kappa_foot": LawParameter(4.0, (1.0, 12.0), "foot touchdown speed / (g·t_a/2)"),
}


def ballistic_speed_ms(aerial_s: float, *, g: float = G) -> float:
    """The centre of mass's landing speed after a symmetric flight of ``aerial_s`` (m/s, > 0)."""
    return g * aerial_s / 2.0


def law_velocities(
    kappa_body: float, kappa_foot: float, aerial_s: float, *, g: float = G
) -> dict[str, float]:
    """v1..v4 (m/s, negative: downward) the flight law gives for one trial."""
    vb = ballistic_speed_ms(aerial_s, g=g)
    body = -kappa_body * vb
    return {"v1": -kappa_foot * vb, "v2": body, "v3": body, "v4": body}


def check_touchdown(touchdown: str, overrides) -> None:
    """Refuse an unknown law, or a value the flight law would overwrite."""
    if touchdown not in TOUCHDOWN_LAWS:
        raise ParameterError(
            f"touchdown = {touchdown!r}: unknown; valid: {', '.join(TOUCHDOWN_LAWS)}"
        )
    if touchdown == "flight":
        given = [n for n in LAW_VELOCITIES if n in (overrides or {})]
        if given:
            raise ParameterError(
                f"{given[0]} = {overrides[given[0]]:g} m/s: the flight touchdown "
                "law sets v1..v4 from the measured aerial time; use "
                "touchdown 'free' (--touchdown free) to set them"
            )


def check_aerial(aerial_s: float | None, source: str) -> float:
    """The measured mean aerial time of a trial, or a one-line error naming it."""
    if aerial_s is None or not aerial_s > 0:
        raise ParameterError(
            f"aerial time of {source}: not measured (no flight between two "
            "stances in the record); the flight touchdown law needs it: use "
            "touchdown 'free' (--touchdown free)"
        )
    return float(aerial_s)
