"""The wearable device as the teleoperation loop sees it: three orientation sensors (upper
arm, forearm, palm) reporting unit quaternions (w, x, y, z) of their segments in an Earth
frame (x east, y north, z up), at ``rate`` Hz, with IMU errors.

Fang et al. 2019 estimate each IMMU's orientation by a quadratic extended Kalman filter
(their Section 2.1); what reaches the mapping is that filter's output, so the model is of
its errors, not of raw gyroscope and magnetometer samples:

- orientation noise: a rotation vector per sensor, each component a first-order
  Gauss-Markov process (correlation time ``noise_time`` s) with standard deviation
  ``tilt_noise_deg`` about the horizontal axes and ``heading_noise_deg`` about the vertical
  (heading rests on the magnetometer and is the worse estimated);
- heading drift: each sensor's yaw drifts at its own constant rate, drawn uniformly in
  ±``drift_deg_per_min``, from the calibration on (``since_calibration`` s before the motion).

The values (0.5° tilt, 1° heading, 0.05 s, up to 2°/min) are typical of MEMS IMMUs with a
Kalman filter (assumed; the paper reports none). The person stands facing ``heading_deg``
(Earth frame, about z); sensors are strapped along the segments' axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter
from scipy.spatial.transform import Rotation

from .human import HumanArm, HumanMotion

__all__ = ["ImuErrors", "DeviceRecord", "record_device", "quaternions_to_matrices"]

DEG = np.pi / 180.0


@dataclass(frozen=True)
class ImuErrors:
    """The device's error model (see the module); ``ImuErrors.none()`` is a perfect device."""

    tilt_noise_deg: float = 0.5
    heading_noise_deg: float = 1.0
    noise_time: float = 0.05
    drift_deg_per_min: float = 2.0
    since_calibration: float = 30.0

    @staticmethod
    def none() -> "ImuErrors":
        return ImuErrors(0.0, 0.0, 0.05, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class DeviceRecord:
    """What the device reported: times (T,), quaternions (T, 12) — upper arm, forearm,
    palm, each (w, x, y, z) — and the reading in the calibration posture (12,)."""

    t: np.ndarray
    quaternions: np.ndarray
    calibration_reading: np.ndarray
    calibration_posture: np.ndarray
    heading_deg: float


def _segment_quaternions(arm: HumanArm, q: np.ndarray, world: np.ndarray) -> np.ndarray:
    return np.concatenate([Rotation.from_matrix(world @ R).as_quat(scalar_first=True)
                           for R in arm.chain.segments(q)])


def record_device(arm: HumanArm, motion: HumanMotion, rng: np.random.Generator, *,
                  errors: ImuErrors = ImuErrors(), heading_deg: float = 35.0) -> DeviceRecord:
    """The device's readings during ``motion`` (sampled at its times) and in the calibration
    posture, with ``errors`` drawn from ``rng``."""
    world = Rotation.from_euler("z", heading_deg * DEG).as_matrix()
    t, n = motion.t, motion.t.size
    dt = float(t[1] - t[0]) if n > 1 else 0.01
    a = np.exp(-dt / errors.noise_time)
    sigma = np.array([errors.tilt_noise_deg, errors.tilt_noise_deg,
                      errors.heading_noise_deg]) * DEG
    rates = rng.uniform(-1.0, 1.0, 3) * errors.drift_deg_per_min * DEG / 60.0
    # AR(1) noise started in its stationary distribution: x_k = a x_{k-1} + √(1−a²) σ ε_k.
    white = rng.standard_normal((n + 1, 3, 3)) * sigma
    white[1:] *= np.sqrt(1.0 - a * a)
    noise = lfilter([1.0], [1.0, -a], white, axis=0)

    def reading(q, k, elapsed):
        out = []
        for s, R in enumerate(arm.chain.segments(q)):
            error = Rotation.from_rotvec(noise[k, s]).as_matrix()
            drift = Rotation.from_euler("z", rates[s] * elapsed).as_matrix()
            out.append(Rotation.from_matrix(drift @ error @ world @ R).as_quat(scalar_first=True))
        return np.concatenate(out)

    quats = np.array([reading(q, k + 1, errors.since_calibration + tk)
                      for k, (q, tk) in enumerate(zip(motion.q, t))])
    calibration = reading(motion.calibration, 0, 0.0)
    return DeviceRecord(t.copy(), quats, calibration, motion.calibration.copy(), heading_deg)


def quaternions_to_matrices(quaternions: np.ndarray) -> np.ndarray:
    """(12,) quaternions (w, x, y, z) ×3 → (3, 3, 3) rotation matrices (normalised first)."""
    quat = np.asarray(quaternions, dtype=float).reshape(3, 4)
    return Rotation.from_quat(quat, scalar_first=True).as_matrix()
