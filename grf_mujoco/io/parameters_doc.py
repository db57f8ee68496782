"""docs/parameters.md and ``grf-mujoco params``, generated from
:data:`grf_mujoco.params.PARAMETERS` (a test keeps the file current).

Regenerate: ``grf-mujoco params --markdown > docs/parameters.md``
"""

from __future__ import annotations

from grf_mujoco.params import (
    BODY_MASS_KG,
    DEG,
    MAX_EXPONENT,
    MAX_THETA0,
    PARAMETERS,
    PRESETS,
    make_params,
)


def rule_text(rule: str) -> str:
    """A parameter rule (``ParamInfo.rule``) as written in the tables: "> 0", "in (0, 5]", ..."""
    return {
        "positive": "> 0",
        "nonnegative": ">= 0",
        "any": "any",
        "downward": "< 0",
        "exponent": f"in (0, {MAX_EXPONENT:g}]",
        "angle": f"within +-{MAX_THETA0 / DEG:g}",
    }[rule]


def parameter_rows() -> list[tuple[str, ...]]:
    """Every parameter of :data:`PARAMETERS` as text cells: name, unit, rule, plausible
    range, each preset's soft-sole default ('' where the speed sets it), description."""
    defaults = {name: make_params(name).user_values() for name in PRESETS}
    rows = []
    for name, info in PARAMETERS.items():
        lo, hi = info.plausible
        cells = ["" if defaults[k][name] is None else f"{defaults[k][name]:g}" for k in PRESETS]
        rows.append((name, info.unit, rule_text(info.rule), f"{lo:g}..{hi:g}", *cells))
        rows[-1] += (info.description,)
    return rows


def parameters_markdown() -> str:
    """The Markdown table of every parameter: unit, rule, plausible range, the presets' values."""
    lines = [
        "# Parameters",
        "",
        "Every parameter as users write it (`--set NAME=VALUE`, `make_params(NAME=VALUE)`),",
        "generated from `grf_mujoco.params.PARAMETERS` (a test keeps this file current).",
        "*Rule*: what every parameter set must satisfy. *Plausible*: a running human's bounds;",
        "`simulate()` refuses a set outside them unless `allow_unphysical=True`",
        f"(`--allow-unphysical`). The body mass m1 + m2 + m3 + m4 must also lie in "
        f"{BODY_MASS_KG[0]:g}..{BODY_MASS_KG[1]:g} kg.",
        "Defaults: the soft sole of each preset (`omega0` empty where the speed sets it).",
        "",
        "| name | unit | rule | plausible | " + " | ".join(PRESETS) + " | what |",
        "|---|---|---|---|" + "---|" * len(PRESETS) + "---|",
    ]
    for name, unit, rule, plausible, *rest in parameter_rows():
        lines.append(f"| `{name}` | {unit} | {rule} | {plausible} | " + " | ".join(rest) + " |")
    return "\n".join(lines) + "\n"
