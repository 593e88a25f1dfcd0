"""Friction identification on the simulated hand as the thesis does it (Sec. 2.1.2, Fig. 2a):
gravity and Coriolis compensated from the controller's model, no friction compensation, no
contact; the joints follow ramps of four slopes under PD, so the disturbance observer's
output is the friction torque, which eq (1) is fitted to per joint and direction."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.trajectories import PiecewisePolynomial

from mpdrake.models.gifu_hand import ACTUATED, HandDescription
from mpdrake.systems.friction import (PiecewiseFriction, fit_piecewise_friction,
                                      hand_truth_friction, ramp_reference)

from .hand import HandWorldOptions, build_hand_world, initialize

#: The thesis' four ramp inputs (Fig. 2a) as joint speeds [rad/s] (its values are not given).
RAMP_SLOPES = (0.5, 1.0, 2.0, 4.0)


@dataclass
class FrictionIdentification:
    identified: PiecewiseFriction
    velocity: np.ndarray          # (T, 16) samples used by the fit, NaN where left out
    friction_torque: np.ndarray   # (T, 16): −T_d*
    time: np.ndarray
    sim_time: float


def ramp_trajectory(slopes=RAMP_SLOPES, travel: float = 0.5) -> PiecewisePolynomial:
    """Every motor ramps over ``travel`` rad at each slope in turn: flexion joints and the
    thumb's roll from 0.2 rad up, the fingers' abduction centred on 0."""
    t, u = ramp_reference(slopes, 0.0, travel)
    low = np.array([-travel / 2 if (name.endswith("_j1") and not name.startswith("thumb"))
                    else 0.2 for name in ACTUATED])
    return PiecewisePolynomial.FirstOrderHold(t, low[:, None] + u[None, :])


def _low_pass(x: np.ndarray, decay: float) -> np.ndarray:
    """y_k = a y_{k−1} + (1 − a) x_{k−1}: the observer's filter, sample by sample."""
    from scipy.signal import lfilter
    y = lfilter([0.0, 1.0 - decay], [1.0, -decay], x, axis=0)
    return y


def identify_friction(description: HandDescription = HandDescription(), *,
                      truth: PiecewiseFriction | None = None, slopes=RAMP_SLOPES,
                      travel: float = 0.5, mass_error: float = 0.10,
                      min_speed: float = 0.15, rate_tolerance: float = 0.1
                      ) -> FrictionIdentification:
    """Run the ramps and fit eq (1).  Samples enter the fit on the ramps' constant-speed
    parts only: |θ̇ − θ̇ref| < rate_tolerance |θ̇ref| and |θ̇| > min_speed (at the turns the
    observer also sees the links' inertia, which it leaves out)."""
    truth = hand_truth_friction() if truth is None else truth
    reference = ramp_trajectory(slopes, travel)
    world = build_hand_world(HandWorldOptions(
        reference=reference, truth_friction=truth, compensation_friction=None,
        momentum_observer=False, mass_error=mass_error), description)
    simulator = Simulator(world.diagram)
    initialize(world, simulator)
    simulator.AdvanceTo(reference.end_time())
    context = simulator.get_context()
    n = len(ACTUATED)
    state = world.logs["state"].FindLog(context)
    t = state.sample_times()
    v = state.data().T[:, n:]
    v_ref = world.logs["reference"].FindLog(context).data().T[:, n:]
    tau = -world.logs["dob"].FindLog(context).data().T
    # The observer's output is the friction torque through its low-pass g/(s + g); eq (1)
    # is linear in θ̇ in each direction, so fit it against θ̇ through the same filter.
    v = _low_pass(v, world.systems["dob"].params.decay)
    keep = (np.abs(v - v_ref) < rate_tolerance * np.abs(v_ref)) & (np.abs(v) > min_speed)
    used = np.where(keep, v, np.nan)
    # fit_piecewise_friction drops |θ̇| < min_speed itself; give it only the kept samples.
    fitted = fit_piecewise_friction(np.where(keep, v, 0.0), np.where(keep, tau, 0.0),
                                    min_speed=min_speed, band=truth.band)
    return FrictionIdentification(fitted, used, tau, t, float(reference.end_time()))
