"""From a planned actuation signal to the CPG's targets (Oikonomou et al. 2023, Sec. 4.2.1):
the periodic part of the ProMP-planned actuation (a window of whole periods between the
conditioning points, whose times are known) reduced by FFT to its offset and dominant
oscillation per motor; numpy only."""

from __future__ import annotations

from typing import Callable

import numpy as np

from mpdrake.common.validation import check_positive
from .features import Oscillation, dominant_oscillation
from .network import CpgGains, CpgTargets


def periodic_part(plan: Callable[[np.ndarray], np.ndarray], start: float, period: float, *,
                  periods: int = 1, samples_per_period: int = 256) -> Oscillation:
    """The dominant oscillation of ``plan`` (t (T,) → actuation (T, n)) over ``periods``
    whole periods from ``start``, sampled on the FFT's grid."""
    period = check_positive(period, "period")
    m = int(samples_per_period)
    t = start + np.arange(int(periods) * m) * (period / m)
    return dominant_oscillation(t, np.asarray(plan(t), float), start=start, period=period,
                                periods=periods, samples_per_period=m)


def gains_for(targets: CpgTargets, *, settling_periods: float = 1.0,
              command_periods: float = 0.25) -> CpgGains:
    """The network's gains for a rhythm (the paper gives none): amplitudes and offsets
    settle within about 1.5 × ``settling_periods`` periods (α = 8 / (settling_periods · P)),
    phases lock at 4 / (settling_periods · P) at the rhythm's mean amplitude, and rhythm
    commands are filtered with a time constant of ``command_periods`` periods."""
    period = 2 * np.pi / check_positive(targets.frequency, "frequency")
    scale = float(np.mean(targets.amplitude))
    return CpgGains.for_network(targets.n,
                                settling_time=settling_periods * period,
                                amplitude_scale=max(scale, 1e-12),
                                command_rate=1.0 / (command_periods * period))
