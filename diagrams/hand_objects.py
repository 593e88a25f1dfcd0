"""Objects placed for a hand's closing motion (the Dexterous Manipulation thesis, Chapter 2): the
motor targets of a closing, and blocks, bars and plates placed so that the fingers meet them at a
chosen time of a minimum-jerk closing or at chosen motor angles.

The closing from θ_start to θ_end over a duration D is the minimum-jerk profile

    θ(t) = θ_start + (θ_end − θ_start) (10 s³ − 15 s⁴ + 6 s⁵),   s = t / D,

evaluated on the nominal model (``hand_model_plant(description, mass_error=0)``), the joints
set through the couplers (q = S θ). Every function takes the hand's ``HandDescription``.
"""

from __future__ import annotations

import numpy as np

from mpdrake.models.gifu_hand import ACTUATED, FINGERS, HandDescription, hand_model_plant


def _check_fingers(fingers, where: str) -> None:
    unknown = [f for f in fingers if f not in FINGERS]
    if unknown:
        raise ValueError(f"{where}(): unknown finger(s) {unknown}; the hand has {list(FINGERS)}")


def closing_targets(flexion: float = np.radians(70.0), fingers=FINGERS[1:]):
    """Motor angles (start, end): the fingers' j2 and j3 from 0 to ``flexion``, abduction
    and thumb at 0.

    Raises:
        ValueError: ``flexion`` not finite, or an unknown finger.
    """
    if not np.isfinite(flexion):
        raise ValueError(f"closing_targets(): flexion must be finite, got {flexion!r}")
    _check_fingers(fingers, "closing_targets")
    start, end = np.zeros(len(ACTUATED)), np.zeros(len(ACTUATED))
    for i, name in enumerate(ACTUATED):
        finger, joint = name.split("_")
        if finger in fingers and joint in ("j2", "j3"):
            end[i] = flexion
    return start, end


def _closing_pose(description: HandDescription, start, end, duration: float,
                  contact_time: float):
    """The nominal hand model and a context at ``contact_time`` of the minimum-jerk closing
    from ``start`` to ``end`` over ``duration``."""
    if not (duration > 0 and 0 <= contact_time <= duration):
        raise ValueError(f"the contact time must lie in the closing [0, {duration}] s "
                         f"(duration > 0), got {contact_time!r}")
    model = hand_model_plant(description, mass_error=0.0)
    context = model.plant.CreateDefaultContext()
    s = contact_time / duration
    shape = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    theta = np.asarray(start) + (np.asarray(end) - np.asarray(start)) * shape
    model.plant.SetPositions(context, model.S @ theta)
    return model, context


def _lowest_point(plant, context, finger: str, radius: float) -> np.ndarray:
    """The finger's lowest surface point (world), over its joints and its tip."""
    frames = [plant.GetFrameByName(f"{finger}_link{i}") for i in (2, 3, 4)] + \
        [plant.GetFrameByName(f"{finger}_link4_end")]
    points = np.array([f.CalcPoseInWorld(context).translation() for f in frames])
    low = points[np.argmin(points[:, 2])].copy()
    low[2] -= radius
    return low


def blocks_below_fingers(description: HandDescription, start, end, duration: float,
                         contact_time: float, fingers=FINGERS[1:],
                         size=(0.10, 0.018, 0.04)) -> list[tuple[tuple, tuple]]:
    """(size, centre) of one rigid block under each of ``fingers`` (a stepped object: the
    fingers differ in length), its top face where the finger's lowest point is at
    ``contact_time`` of the minimum-jerk closing from ``start`` to ``end`` over
    ``duration`` (the nominal kinematics; the palm faces down), so all fingers meet the
    object at that time.

    Raises:
        ValueError: ``contact_time`` outside [0, ``duration``], or an unknown finger.
    """
    _check_fingers(fingers, "blocks_below_fingers")
    model, context = _closing_pose(description, start, end, duration, contact_time)
    x0 = description.palm_position[0] + description.palm_length / 2 + 0.005
    blocks = []
    for finger in fingers:
        low = _lowest_point(model.plant, context, finger, description.link_radius)
        blocks.append((tuple(size), (x0 + size[0] / 2, low[1], low[2] - size[2] / 2)))
    return blocks


def bar_under_finger(description: HandDescription, start, end, duration: float,
                     contact_time: float, finger: str = "index", radius: float = 0.02,
                     length: float = 0.12) -> tuple[float, float, tuple]:
    """(radius, length, centre) of a bar across the fingers (along the world's y) whose top
    touches ``finger``'s middle joint (PIP) from below at ``contact_time`` of the
    minimum-jerk closing: the finger then lies on it with its middle and distal phalanges
    and wraps around it, as a hand closing on a handle it did not expect.

    Raises:
        ValueError: ``contact_time`` outside [0, ``duration``], or an unknown finger.
    """
    _check_fingers([finger], "bar_under_finger")
    model, context = _closing_pose(description, start, end, duration, contact_time)
    pip = model.plant.GetFrameByName(f"{finger}_link3").CalcPoseInWorld(context).translation()
    return radius, length, (pip[0], description.palm_position[1],
                            pip[2] - description.link_radius - radius)


def plate_under(description: HandDescription, theta, finger: str, size=(0.05, 0.03, 0.02),
                depth: float = 0.0) -> tuple[tuple, tuple]:
    """(size, centre) of a plate whose top face touches ``finger``'s lowest point at motor
    angles ``theta`` (``depth`` > 0 sinks the face by that much below it).

    Raises:
        ValueError: an unknown finger, or ``theta`` not one angle per motor.
    """
    _check_fingers([finger], "plate_under")
    if np.shape(theta) != (len(ACTUATED),):
        raise ValueError(f"plate_under(): theta must hold {len(ACTUATED)} motor angles, got "
                         f"shape {np.shape(theta)}")
    model = hand_model_plant(description, mass_error=0.0)
    context = model.plant.CreateDefaultContext()
    model.plant.SetPositions(context, model.S @ np.asarray(theta))
    low = _lowest_point(model.plant, context, finger, description.link_radius)
    return tuple(size), (low[0], low[1], low[2] - depth - size[2] / 2)


__all__ = ["closing_targets", "blocks_below_fingers", "bar_under_finger", "plate_under"]
