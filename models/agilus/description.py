"""The KUKA KR 6 R900 sixx (KR AGILUS) as numbers: kinematics, limits, assumed inertias and
the position servo that stands in for the KUKA controller (KR C4)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

JOINTS = ("a1", "a2", "a3", "a4", "a5", "a6")

# Joint origins in the parent link's frame at q = 0 and the joint axes (KUKA's kinematics
# as in its KR AGILUS sixx specification: 400 mm base height, 25 mm A1-A2 offset, 455 mm
# upper arm, 35 mm A3-A4 offset, 420 mm forearm, 80 mm to the flange; the same numbers and
# axis signs as the ROS-Industrial kuka_kr6_support description of this robot). At q = 0 the
# upper arm and the forearm point along +x; KUKA's home (0, -90°, 90°, 0, 0, 0) holds the upper
# arm vertical and the forearm horizontal. Joint order roll, pitch, pitch, roll, pitch, roll
# (RPPRPR), as the Dexterous Manipulation thesis describes the arm.
ORIGINS = np.array([[0.0, 0.0, 0.400], [0.025, 0.0, 0.0], [0.455, 0.0, 0.0],
                    [0.0, 0.0, 0.035], [0.420, 0.0, 0.0], [0.080, 0.0, 0.0]])
AXES = np.array([[0, 0, -1], [0, 1, 0], [0, 1, 0], [-1, 0, 0], [0, 1, 0], [-1, 0, 0]], float)
# KR 6 R900 sixx specification: range of motion and maximum speeds (°, °/s)
LIMITS_DEG = np.array([[-170, 170], [-190, 45], [-120, 156], [-185, 185], [-120, 120],
                       [-350, 350]], float)
SPEEDS_DEG = np.array([360, 300, 360, 381, 388, 615], float)
HOME_DEG = np.array([0.0, -90.0, 90.0, 0.0, 0.0, 0.0])
# Each link's shape for its assumed inertia and its geometry (in the link's frame, at its
# joint): the centre of a uniform cylinder, its axis and its length. Link 1 is the rotating
# column (vertical), link 3 the elbow housing (along the pitch axis), the others run along
# their segment to the next joint; link 6 is the flange disk.
LINK_SHAPES = (((0.0125, 0.0, -0.10), "z", 0.20), ((0.2275, 0.0, 0.0), "x", 0.455),
               ((0.0, 0.0, 0.0175), "y", 0.14), ((0.21, 0.0, 0.0), "x", 0.42),
               ((0.04, 0.0, 0.0), "x", 0.08), ((0.01, 0.0, 0.0), "x", 0.02))


@dataclass(frozen=True)
class AgilusDescription:
    """The arm's numbers. Kinematics, limits and speeds are KUKA's (see ``ORIGINS``); the
    total mass, 52 kg, is KUKA's too, but its split over the links, the centres of mass and
    the inertias are assumptions (KUKA publishes none): each link a uniform cylinder of the
    given radius along its segment, the base 19 kg of the 52 (welded, it never moves).

    The servo: KUKA's controller is closed; it is position-controlled (torque control is
    locked on the thesis' arm) and reaches a commanded position "by the next cycle". It is
    modelled as SAP's implicit PD on each joint (``servo_bandwidth_hz``, critically damped,
    on the link inertia ``servo_inertia`` (kg·m², an assumption of each joint's largest
    inertia about its axis, motors included) with gravity compensated by the plant's own
    model. 25 Hz puts its time constant at 6.4 ms, under two 4 ms RSI cycles.
    """

    masses: tuple[float, ...] = (12.0, 9.0, 6.0, 4.0, 1.5, 0.5)  # kg, links 1-6 (assumed)
    radii: tuple[float, ...] = (0.10, 0.07, 0.07, 0.05, 0.045, 0.04)  # m (assumed)
    base_mass: float = 19.0
    servo_bandwidth_hz: float = 25.0
    servo_inertia: tuple[float, ...] = (4.0, 4.0, 1.5, 0.15, 0.1, 0.02)
    effort_limits: tuple[float, ...] = (300.0, 300.0, 150.0, 30.0, 30.0, 20.0)  # N·m (assumed)
    joint_damping: float = 0.0
    home: np.ndarray = field(default_factory=lambda: np.radians(HOME_DEG))

    def __post_init__(self) -> None:
        for name in ("masses", "radii", "servo_inertia", "effort_limits"):
            value = np.asarray(getattr(self, name), float)
            if value.shape != (6,) or not np.all(np.isfinite(value)) or np.any(value <= 0):
                raise ValueError(f"{name} must be 6 finite numbers > 0, got {value}")
        if not (np.isfinite(self.servo_bandwidth_hz) and self.servo_bandwidth_hz > 0):
            raise ValueError(f"servo_bandwidth_hz must be > 0, got {self.servo_bandwidth_hz}")
        home = np.asarray(self.home, float)
        lower, upper = self.position_limits
        if home.shape != (6,) or np.any(home < lower) or np.any(home > upper):
            raise ValueError(f"home must be 6 joint angles inside the limits, got {home}")

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint limits (rad)."""
        return np.radians(LIMITS_DEG[:, 0]), np.radians(LIMITS_DEG[:, 1])

    @property
    def velocity_limits(self) -> np.ndarray:
        """Maximum joint speeds (rad/s)."""
        return np.radians(SPEEDS_DEG)

    @property
    def servo_gains(self) -> tuple[np.ndarray, np.ndarray]:
        """(Kp, Kd) of the joints' PD: I ω², 2 I ω (critically damped on ``servo_inertia``)."""
        omega = 2 * np.pi * self.servo_bandwidth_hz
        inertia = np.asarray(self.servo_inertia, float)
        return inertia * omega ** 2, 2 * inertia * omega
