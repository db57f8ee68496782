"""The progress bar every long run shows (tqdm, on stderr): many cases, or one long stance."""

from __future__ import annotations

import sys
from typing import TextIO

from tqdm import tqdm

#: an automatic bar appears only once a run has taken this long (s), and only on a terminal
PROGRESS_DELAY_S = 2.0


def progress_bar(
    total: int,
    *,
    enabled: bool | None = None,
    stream: TextIO | None = None,
    label: str = "cases",
    unit: str = "cases",
    delay_s: float = PROGRESS_DELAY_S,
) -> tqdm:
    """A tqdm bar counting ``unit`` on ``stream`` (stderr by default).

    ``enabled``: True always draws, False never, None (auto) only on a
    terminal and only once the run has taken ``delay_s``, so that short runs
    stay silent.
    """
    bar_format = (
        f"{{desc}} |{{bar}}| {{n_fmt}}/{{total_fmt}} {unit} [{{elapsed}}, ~{{remaining}} left]"
    )
    return tqdm(
        total=total,
        desc=label,
        file=sys.stderr if stream is None else stream,
        disable=None if enabled is None else not enabled,
        delay=delay_s if enabled is None else 0.0,
        bar_format=bar_format,
        leave=True,
    )
