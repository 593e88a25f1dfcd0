"""The measured response of the dual-arm loop to the follower's coupling term, the data the
ILC gains of Gams, Ude and Morimoto 2015 are chosen from (``systems.coupling.gains``;
``coupling_calibration`` gives it as the plain data those functions take).

With the learning and the online feedback off (C = 0), the follower's coupling input gets a
feedforward along the direction that moves its palm in z,

    u(φ) = a(φ) J_zᵀ / ‖J_z‖²          (so J_z u = a, in m/s; J_z the z row of the
                                          left palm's Jacobian at the start pose),

with a = 1 (static) or a = cos(kφ) (the k-th harmonic of the shaking, φ the DP phase), and
the change of the relative z error x_2 − x_d over the epoch's last period, against an
epoch with u = 0, gives the loop's response P(kΩ) = Δ(relative z) / a in seconds: the
coupled DP-DMP (eq (3): u enters ẏ and the DMP's spring pulls y back, so its static gain is
1/(Ω β_z)), the arm's servo (which gets u in the desired velocity but not u̇ in the desired
acceleration: a lag) and the box's springs (which hold the palms together). Why we measure:
the loop gain of eq (7)'s feedback is C K_z ‖J_z‖² P, and ILC converges at a frequency only
where |Q (1 − L G)| < |1 + C G| (Bristow et al. 2006), which depends on P's phase.

On an arm built with the force error of eq (9), the same epochs also give the response of
the z force the left hand exerts on the box, P_F(kΩ) = ΔF_z / a (N·s/m): −P_F(0)/P(0) is
the stiffness the "force sensor" sees per metre of relative z error, the spring of eq (5)
that makes it equal to eq (9).
"""

from __future__ import annotations

import numpy as np

from mpdrake.systems.coupling.ilc import regress_coupling

from .dual_arm import DualArm


def palm_z_jacobian(arm: DualArm) -> np.ndarray:
    """J_z (4,): the z row of the left palm's translational Jacobian with respect to the
    follower's joints, at the DMPs' start pose."""
    from pydrake.multibody.tree import JacobianWrtVariable

    from mpdrake.systems.coupling import follower_velocity_indices

    plant = arm.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, arm.world.right_arm, arm.leader.primitive.y0)
    plant.SetPositions(context, arm.world.left_arm, arm.follower.primitive.y0)
    J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, arm.world.left_palm,
                                          np.zeros(3), plant.world_frame(), plant.world_frame())
    return J[5, follower_velocity_indices(plant, arm.world.left_arm)]


def _harmonic(signal, k: int, phi) -> complex:
    """The complex amplitude A of signal ≈ Re(A e^{ikφ}) + c (least squares); the mean for
    k = 0."""
    if k == 0:
        return complex(signal.mean())
    X = np.column_stack([np.cos(k * phi), np.sin(k * phi), np.ones(phi.size)])
    c, s, _ = np.linalg.lstsq(X, signal, rcond=None)[0]
    return complex(c - 1j * s)


def coupling_response(arm: DualArm, harmonics=(0, 1, 2, 3), *, force: bool = False
                      ) -> dict[int, complex] | tuple[dict[int, complex], dict[int, complex]]:
    """P(kΩ) (s) for each harmonic k (0: static) as described in the module docstring;
    one epoch per harmonic plus one reference epoch. With ``force=True`` (an arm built with
    ``error="force"``) also P_F(kΩ) (N·s/m): returns (P, P_F). The arm's learned feedforward
    and feedback gain are restored afterwards."""
    harmonics = [int(k) for k in harmonics]
    if not harmonics or any(k < 0 for k in harmonics):
        raise ValueError(f"harmonics must be whole numbers >= 0, got {harmonics}")
    if force and "wrench" not in arm.logs:
        raise ValueError('force=True needs an arm built with error="force" (it logs the '
                         "hand's wrench)")
    source_context = arm.context_of(arm.source)
    saved_weights = arm.source.feedforward_weights(source_context)
    saved_gain = arm.source.feedback_gain(source_context)
    Jz = palm_z_jacobian(arm)
    try:
        arm.source.set_feedback_gain(source_context, 0.0)
        arm.source.set_feedforward_weights(source_context, np.zeros_like(saved_weights))
        reference = arm.run_epoch()
        last = reference.t >= reference.t[-1] - arm.period
        phi = reference.phase[:, 1]
        out, out_force = {}, {}
        for k in harmonics:
            a = np.ones_like(phi) if k == 0 else np.cos(k * phi)
            W = regress_coupling(reference.phase, a[:, None] * Jz[None, :] / (Jz @ Jz),
                                 arm.source.basis)
            arm.source.set_feedforward_weights(source_context, W)
            log = arm.run_epoch()
            # divided by what the kernels made of a (the applied J_z u), not by a itself
            applied = _harmonic(log.feedforward[last] @ Jz, k, phi[last])
            change = log.relative_error[last, 2] - reference.relative_error[last, 2]
            out[k] = _harmonic(change, k, phi[last]) / applied
            if force:
                change = log.wrench[last, 2] - reference.wrench[last, 2]
                out_force[k] = _harmonic(change, k, phi[last]) / applied
    finally:
        arm.source.set_feedforward_weights(source_context, saved_weights)
        arm.source.set_feedback_gain(source_context, saved_gain)
    return (out, out_force) if force else out


def coupling_calibration(arm: DualArm, harmonics=(0, 1, 2, 3), *, force: bool | None = None
                         ) -> dict:
    """The measured responses of ``coupling_response`` (the static one always included) and
    ‖J_z‖², as the plain data ``systems.coupling.gains`` takes: {"jz_norm2": m²/rad²,
    "response": {"k": [re, im]} (s), "dmp": {"alpha_z", "beta_z", "omega"} of the follower's
    DMP}, and with ``force`` (default: when the arm logs the hand's wrench, i.e. was built with
    ``error="force"``) "force_response": {"k": [re, im]} (N·s/m) and "spring": the stiffness
    −P_F(0)/P(0) the force sensor sees per metre of relative z error (N/m)."""
    harmonics = tuple(sorted(set(int(k) for k in harmonics) | {0}))
    if force is None:
        force = "wrench" in arm.logs
    Jz = palm_z_jacobian(arm)
    response, force_response = coupling_response(arm, harmonics, force=True) if force else \
        (coupling_response(arm, harmonics), None)
    plain = lambda r: {str(k): [p.real, p.imag] for k, p in r.items()}  # noqa: E731
    system = arm.follower.primitive.system
    out = {"jz_norm2": float(Jz @ Jz), "response": plain(response),
           "dmp": {"alpha_z": float(system.alpha_z), "beta_z": float(system.beta_z),
                   "omega": float(arm.follower.primitive.tempo)}}
    if force_response is not None:
        out.update(force_response=plain(force_response),
                   spring=force_response[0].real / response[0].real)
    return out


__all__ = ["coupling_calibration", "coupling_response", "palm_z_jacobian"]
