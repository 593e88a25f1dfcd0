"""The hand as a MultibodyPlant: the simulated ("truth") hand with its motors, couplers and
collision geometry (``make_hand_plant``), and the controller's nominal model with the errors
of an identified model (``hand_model_plant``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, Capsule, CollisionFilterDeclaration, SceneGraph, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, CoulombFriction,
                                     DiscreteContactApproximation, MultibodyPlant)
from pydrake.multibody.tree import (FixedOffsetFrame, Frame, ModelInstanceIndex, RevoluteJoint,
                                    RigidBody, RotationalInertia, SpatialInertia, UnitInertia)
from pydrake.systems.framework import DiagramBuilder

from mpdrake.common.validation import check_plant_time_step

from .description import ACTUATED, COUPLED, FINGERS, HandDescription, coupling_matrices

_GREY, _DARK = [0.7, 0.7, 0.75, 1.0], [0.3, 0.3, 0.35, 1.0]
#: Rubber-like fingertips on hard objects (assumed).
FINGER_FRICTION = CoulombFriction(0.8, 0.8)


@dataclass(frozen=True)
class HandPlant:
    """What :func:`make_hand_plant` / :func:`hand_model_plant` built."""

    plant: MultibodyPlant
    scene_graph: SceneGraph | None
    hand: ModelInstanceIndex
    #: Fingertip frames (centre of the distal capsule's end sphere), in FINGERS order.
    tips: tuple[Frame, ...]
    #: v = S v_m (nv × 16) and the motors' torque map B (nv × 16); see coupling_matrices.
    S: np.ndarray
    B: np.ndarray
    description: HandDescription


def _phalanx_inertia(mass: float, length: float, radius: float) -> SpatialInertia:
    """A solid cylinder of ``length`` along +x from the body origin."""
    axial = mass * radius ** 2 / 2
    transverse = mass * (3 * radius ** 2 + length ** 2) / 12
    return SpatialInertia.MakeFromCentralInertia(
        mass, [length / 2, 0.0, 0.0], RotationalInertia(axial, transverse, transverse))


def link_inertia(d: HandDescription, finger: str, i: int, scale_m: float = 1.0,
                 scale_c: float = 1.0) -> SpatialInertia:
    """The spatial inertia of ``finger``'s link i + 1 (0: the abduction link, a small solid
    sphere; 1-3: the phalanges, solid cylinders), its mass times ``scale_m`` and its centre
    of mass times ``scale_c`` (an identified model's errors; the unit inertia about the
    link origin kept). The one formula both the built plants and ``HandModelErrors`` use."""
    mass, r = d.link_masses[i], d.link_radius
    if i == 0:
        return SpatialInertia.MakeFromCentralInertia(
            mass * scale_m, [0.0, 0.0, 0.0], RotationalInertia(
                *(3 * [0.4 * mass * scale_m * r ** 2])))
    nominal = _phalanx_inertia(mass, d.phalanx_lengths(finger)[i - 1], r)
    return SpatialInertia(mass * scale_m, nominal.get_com() * scale_c,
                          UnitInertia(*np.diag(nominal.CalcRotationalInertia()
                                               .CopyToFullMatrix3()) / mass))


def _geometry(plant, body, X_BG, shape, name, color) -> None:
    if not plant.geometry_source_is_registered():
        return
    plant.RegisterVisualGeometry(body, X_BG, shape, f"{name}_visual", np.array(color))
    plant.RegisterCollisionGeometry(body, X_BG, shape, f"{name}_collision", FINGER_FRICTION)


def _add_finger(plant, d: HandDescription, instance, palm: RigidBody, finger: str,
                errors: dict) -> tuple[list[RigidBody], Frame]:
    """Four revolute joints: j1 about the base frame's z (abduction; the thumb's roll about
    its long axis x), j2-j4 flexion about -y (positive curls a finger towards the palm
    side +z, the thumb towards the fingers).  Link frames sit at their proximal joint with x
    along the link."""
    lengths = d.phalanx_lengths(finger)
    r = d.link_radius
    if finger == "thumb":
        # x_T along the thumb (the palm's normal tilted towards +y), z_T = the palm's +x, so
        # flexion (about −y_T) curls the thumb towards the fingers.
        s, c = np.sin(d.thumb_tilt), np.cos(d.thumb_tilt)
        R_PT = RotationMatrix(np.array([[0.0, 0.0, 1.0], [s, -c, 0.0], [c, s, 0.0]]))
        X_PB = RigidTransform(R_PT, [d.thumb_base[0], d.thumb_base[1],
                                     d.palm_thickness / 2])
        j1_axis, j1_limits = [1.0, 0.0, 0.0], d.thumb_roll_limits
    else:
        y = d.finger_base_y[FINGERS.index(finger) - 1]
        X_PB = RigidTransform([d.palm_length / 2, y, 0.0])
        j1_axis, j1_limits = [0.0, 0.0, 1.0], d.abduction_limits
    base = plant.AddFrame(FixedOffsetFrame(f"{finger}_base", palm.body_frame(), X_PB))
    bodies, parent_frame = [], base
    for i in range(4):
        length = 0.0 if i == 0 else lengths[i - 1]
        inertia = link_inertia(d, finger, i, *errors.get(f"{finger}_link{i + 1}", (1.0, 1.0)))
        body = plant.AddRigidBody(f"{finger}_link{i + 1}", instance, inertia)
        axis = j1_axis if i == 0 else [0.0, -1.0, 0.0]
        limits = j1_limits if i == 0 else d.flexion_limits
        joint = plant.AddJoint(RevoluteJoint(
            f"{finger}_j{i + 1}", parent_frame, body.body_frame(), axis, limits[0],
            limits[1]))
        if joint.name() in ACTUATED:
            actuator = plant.AddJointActuator(joint.name(), joint, d.effort_limit)
            actuator.set_default_rotor_inertia(d.rotor_inertia)
            actuator.set_default_gear_ratio(d.gear_ratio)
        if i == 0:
            _geometry(plant, body, RigidTransform(), Sphere(r), body.name(), _DARK)
        else:
            _geometry(plant, body, RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2),
                                                  [length / 2, 0.0, 0.0]),
                      Capsule(r, length), body.name(), _GREY)
        bodies.append(body)
        parent_frame = plant.AddFrame(FixedOffsetFrame(
            f"{finger}_link{i + 1}_end", body.body_frame(), RigidTransform([length, 0, 0])))
    return bodies, parent_frame


def add_hand(plant: MultibodyPlant, description: HandDescription = HandDescription(), *,
             scene_graph: SceneGraph | None = None, parent_frame: Frame | None = None,
             X_PH: RigidTransform | None = None, couplers: bool = True,
             errors: dict | None = None) -> tuple[ModelInstanceIndex, RigidBody,
                                                  tuple[Frame, ...]]:
    """Add the hand to ``plant`` before ``Finalize``: the palm welded to ``parent_frame`` at
    ``X_PH`` (default: the world frame at ``description.palm_position`` rolled by
    ``palm_roll``), the 20 joints, 16 motors and, with ``couplers``, the j4 = j3 couplers
    (SAP only). With ``scene_graph`` the hand's own links are filtered from colliding with
    each other (they overlap at their joints). Returns (model instance, palm, fingertips)."""
    d, errors = description, errors or {}
    instance = plant.AddModelInstance("gifu_hand")
    palm = plant.AddRigidBody("palm", instance, SpatialInertia.SolidBoxWithMass(
        d.palm_mass, d.palm_length, d.palm_width, d.palm_thickness))
    if parent_frame is None:
        parent_frame = plant.world_frame()
        if X_PH is None:
            X_PH = RigidTransform(RotationMatrix.MakeXRotation(d.palm_roll),
                                  list(d.palm_position))
    plant.WeldFrames(parent_frame, palm.body_frame(),
                     RigidTransform() if X_PH is None else X_PH)
    _geometry(plant, palm, RigidTransform(), Box(d.palm_length, d.palm_width,
                                                 d.palm_thickness), "palm", _DARK)
    bodies, tips = [palm], []
    for finger in FINGERS:
        links, tip = _add_finger(plant, d, instance, palm, finger, errors)
        bodies += links
        tips.append(tip)
    if couplers:
        for follower, leader in COUPLED.items():
            plant.AddCouplerConstraint(plant.GetJointByName(follower, instance),
                                       plant.GetJointByName(leader, instance), 1.0, 0.0)
    if scene_graph is not None:
        # No self-contact: the hand's links overlap at their joints by construction.
        scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(
            plant.CollectRegisteredGeometries(bodies)))
    return instance, palm, tuple(tips)


def _build(d: HandDescription, time_step: float, builder, errors: dict,
           couplers: bool) -> HandPlant:
    if builder is None:
        plant, scene_graph = MultibodyPlant(time_step=time_step), None
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
    instance, _, tips = add_hand(plant, d, scene_graph=scene_graph, couplers=couplers,
                                 errors=errors)
    return HandPlant(plant, scene_graph, instance, tips, np.zeros(0), np.zeros(0), d)


def _finalized(hand: HandPlant, finalize: bool) -> HandPlant:
    if not finalize:
        return hand
    hand.plant.Finalize()
    S, B = coupling_matrices(hand.plant, hand.hand)
    return HandPlant(hand.plant, hand.scene_graph, hand.hand, hand.tips, S, B,
                     hand.description)


def make_hand_plant(description: HandDescription = HandDescription(), *,
                    time_step: float = 2e-3, builder: DiagramBuilder | None = None,
                    finalize: bool = True) -> HandPlant:
    """The simulated hand: palm welded at ``description.palm_position`` (palm facing down by
    default), 20 revolute joints, 16 motors (rotor inertia, gear ratio, effort limit), the
    fingers' j4 coupled 1:1 to their j3 by SAP coupler constraints (so ``time_step`` must be
    > 0), collision geometry on every link when ``builder`` is given.  With
    ``finalize=False`` add objects, then call ``plant.Finalize()`` and
    :func:`coupling_matrices` yourself (S and B are empty until then).
    """
    if not isinstance(description, HandDescription):
        raise TypeError("make_hand_plant(): description must be a HandDescription, "
                        f"got {type(description).__name__}")
    time_step = check_plant_time_step(time_step, "make_hand_plant")
    if time_step == 0.0:
        raise ValueError("make_hand_plant(): the couplers need a discrete (SAP) plant, "
                         "time_step > 0")
    hand = _build(description, time_step, builder, {}, couplers=True)
    hand.plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    return _finalized(hand, finalize)


def model_errors(mass_error: float = 0.10, random_state: int = 0) -> dict:
    """Relative errors of an identified model: per phalanx a mass factor 1 + δ and a
    centre-of-mass factor 1 + δ', δ, δ' uniform in ±mass_error, drawn in FINGERS × link
    order from ``numpy.random.default_rng(random_state)``."""
    rng = np.random.default_rng(random_state)
    draws = rng.uniform(-mass_error, mass_error, size=(len(FINGERS), 4, 2))
    return {f"{f}_link{i + 1}": (1.0 + draws[k, i, 0], 1.0 + draws[k, i, 1])
            for k, f in enumerate(FINGERS) for i in range(4)}


def hand_model_plant(description: HandDescription = HandDescription(), *,
                     mass_error: float = 0.10, random_state: int = 0) -> HandPlant:
    """The controller's model: continuous, no geometry, no couplers (a controller reduces to
    the 16 motor coordinates with S), the same motors, and link masses and centres of mass
    off by :func:`model_errors` (``mass_error=0`` gives the exact model)."""
    errors = model_errors(mass_error, random_state) if mass_error > 0 else {}
    return _finalized(_build(description, 0.0, None, errors, couplers=False), True)
