"""A cheap, physical grasp for pick-and-place: a SAP weld constraint switched per context.

Why not fingers that close on the object?  A friction grasp by contact needs finger joints,
finger controllers, fine contact geometry and small time steps, and it is fragile (the
object slips or is squeezed out).  The compliant-movement-primitive experiments (Denisa et
al. 2016) need something else: an object of known mass that loads the arm exactly like a
held object — its weight and its inertial forces pass through the gripper into the joints
— and that is a free body on the table before the grasp and after the release.

``WeldGrasp`` gives exactly that.  Before ``Finalize()`` it adds one weld constraint between
the payload and a "carriage" on the gripper: a chain of three prismatic and three revolute
joints from the nominal hold pose X_GO, always locked (``Joint.Lock``), with 1 g links.
SAP (Drake's convex discrete solver, which also solves the contacts) enforces the weld and
the locks in the same solve, so a held payload costs one 6-dof constraint per step.
Whether the payload is held is the constraint's active status in the plant context:
inactive, the payload is an ordinary free body in contact with the table; active, it rides
with the gripper.  ``try_grasp`` closes the hand only when the payload is (within a
tolerance) where the hand holds it; it then sets the locked carriage to the payload's actual
pose relative to the hand and activates the weld, so the fingers take the object where it
is, as a real hand does, instead of yanking it over the residual offset (a rigid weld at a
fixed X_GO pulls a payload 3 mm off in a few steps, with torque spikes of 100 N·m that would
swamp every tracking error the experiments measure).

Drake facts (checked with drake 1.51.1): ``MultibodyPlant.AddWeldConstraint`` needs a
discrete plant whose solver is SAP (``get_discrete_contact_solver() == kSap``; the default
approximation ``kLagged`` and also ``kSap``/``kSimilar`` use it, ``kTamsi`` does not) and must
be called before ``Finalize()``.  Every constraint starts ACTIVE in a new context, so call
:meth:`WeldGrasp.deactivate` on each context before simulating the pick.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import DiscreteContactSolver, MultibodyPlant
from pydrake.multibody.tree import (FixedOffsetFrame, Frame, ModelInstanceIndex, PrismaticJoint,
                                    RevoluteJoint, RigidBody, SpatialInertia)

__all__ = ["WeldGrasp", "payload_pose_for_grasp"]


class WeldGrasp:
    """Grasp ``payload_body`` with ``gripper_frame`` by a weld constraint (build before Finalize).

    Args:
        plant: a discrete ``MultibodyPlant`` with the SAP solver, not yet finalized.
        gripper_frame: the gripper's grasp frame G (e.g. ``grasp_frame`` of the gripper).
        payload_body: the free payload body, with body frame O.
        X_GO: the pose of O in G while held (``mpdrake.models.payload_in_grasp_frame()``).
        own_instance: put the six carriage joints in a model instance of their own (needed
            when G is on the arm's own instance, so that instance's state stays the arm's).

    Attributes:
        constraint_id: the ``MultibodyConstraintId`` of the weld.

    Raises:
        TypeError: arguments of the wrong type.
        ValueError: plant finalized or continuous, solver not SAP, frame or body of another
            plant, or the payload is the gripper frame's body.
    """

    def __init__(self, plant: MultibodyPlant, gripper_frame: Frame, payload_body: RigidBody,
                 X_GO: RigidTransform, *, own_instance: bool = False):
        _check_plant(plant)
        if not isinstance(gripper_frame, Frame):
            raise TypeError(f"WeldGrasp: gripper_frame must be a Frame, "
                            f"got {type(gripper_frame).__name__}")
        if not isinstance(payload_body, RigidBody):
            raise TypeError(f"WeldGrasp: payload_body must be a RigidBody, "
                            f"got {type(payload_body).__name__}")
        if not isinstance(X_GO, RigidTransform):
            raise TypeError(f"WeldGrasp: X_GO must be a RigidTransform, got {type(X_GO).__name__}")
        if gripper_frame.GetParentPlant() is not plant or payload_body.GetParentPlant() is not plant:
            raise ValueError("WeldGrasp: gripper_frame and payload_body must belong to plant")
        if gripper_frame.body().index() == payload_body.index():
            raise ValueError("WeldGrasp: the payload body is the gripper frame's own body")
        self.plant = plant
        self.gripper_frame = gripper_frame
        self.payload_body = payload_body
        self.X_GO = RigidTransform(X_GO)
        self._carriage = _add_carriage(plant, gripper_frame, self.X_GO, own_instance)
        self.constraint_id = plant.AddWeldConstraint(
            self._carriage[-1].child_body(), RigidTransform(), payload_body, RigidTransform())

    def grasp_error(self, plant_context) -> tuple[float, float]:
        """(position error [m], orientation error [rad]) of the payload from X_GO."""
        X_GO_now = self.payload_body.body_frame().CalcPose(plant_context, self.gripper_frame)
        X_err = self.X_GO.inverse() @ X_GO_now
        angle = AngleAxis(X_err.rotation().matrix()).angle()
        return float(np.linalg.norm(X_err.translation())), float(abs(angle))

    def try_grasp(self, plant_context, tolerance: float = 0.02,
                  angle_tolerance: float = 0.2) -> bool:
        """Close the hand: hold the payload if it is within tolerance of X_GO.

        Returns True and activates the weld when the payload's position error is below
        ``tolerance`` [m] and its orientation error below ``angle_tolerance`` [rad] (or when
        it is already held); otherwise returns False and leaves the weld inactive.

        Raises:
            ValueError: a tolerance is not finite and > 0.
        """
        for name, value in (("tolerance", tolerance), ("angle_tolerance", angle_tolerance)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"try_grasp(): {name} must be finite and > 0, got {value}")
        if self.is_held(plant_context):
            return True
        position_error, angle_error = self.grasp_error(plant_context)
        if position_error < tolerance and angle_error < angle_tolerance:
            self._set_carriage(plant_context, self._offset(plant_context))
            self.plant.SetConstraintActiveStatus(plant_context, self.constraint_id, True)
            return True
        return False

    def _offset(self, plant_context) -> RigidTransform:
        """The payload's pose relative to the nominal hold pose X_GO."""
        X_GO_now = self.payload_body.body_frame().CalcPose(plant_context, self.gripper_frame)
        return self.X_GO.inverse() @ X_GO_now

    def _set_carriage(self, plant_context, X_offset: RigidTransform) -> None:
        """Locked joints x, y, z, yaw, pitch, roll realise X_offset = T(p) Rz Ry Rx."""
        rpy = RollPitchYaw(X_offset.rotation())
        values = (*X_offset.translation(), rpy.yaw_angle(), rpy.pitch_angle(), rpy.roll_angle())
        for joint, value in zip(self._carriage, values):
            if isinstance(joint, PrismaticJoint):
                joint.set_translation(plant_context, value)
            else:
                joint.set_angle(plant_context, value)
            joint.Lock(plant_context)

    def release(self, plant_context) -> None:
        """Open the hand: the payload becomes a free body again (it falls or rests)."""
        self.deactivate(plant_context)

    def deactivate(self, plant_context) -> None:
        """Make the weld inactive in ``plant_context`` and lock the carriage at X_GO; call it
        on every new context."""
        self.plant.SetConstraintActiveStatus(plant_context, self.constraint_id, False)
        self._set_carriage(plant_context, RigidTransform())

    def is_held(self, plant_context) -> bool:
        """Whether the weld is active, i.e. the payload is held, in ``plant_context``."""
        return self.plant.GetConstraintActiveStatus(plant_context, self.constraint_id)


def payload_pose_for_grasp(plant: MultibodyPlant, plant_context, q_pick, X_GO: RigidTransform,
                           *, grasp_frame: Frame | None = None,
                           arm_instance: ModelInstanceIndex | None = None) -> RigidTransform:
    """X_WO: where the payload must rest so that the hand holds it with the arm at ``q_pick``.

    Forward kinematics of the grasp frame at ``q_pick`` composed with ``X_GO``; the scene
    builder places the payload there (and the table under it, ``table_pose_under``).
    ``plant_context`` is not modified (a clone is used).

    Args:
        q_pick: positions of ``arm_instance`` (default: the instance named ``lwr4``).
        grasp_frame: default: the plant's only frame named ``grasp_frame``.

    Raises:
        ValueError: no such arm or frame, or ``q_pick`` has the wrong size or is not finite.
    """
    if not isinstance(X_GO, RigidTransform):
        raise TypeError(f"payload_pose_for_grasp(): X_GO must be a RigidTransform, "
                        f"got {type(X_GO).__name__}")
    if grasp_frame is None:
        if not plant.HasFrameNamed("grasp_frame"):
            raise ValueError("payload_pose_for_grasp(): the plant has no frame 'grasp_frame'; "
                             "add the gripper (mpdrake.models.add_gripper) or pass grasp_frame")
        grasp_frame = plant.GetFrameByName("grasp_frame")
    if arm_instance is None:
        if not plant.HasModelInstanceNamed("lwr4"):
            raise ValueError("payload_pose_for_grasp(): no model instance 'lwr4'; "
                             "pass arm_instance")
        arm_instance = plant.GetModelInstanceByName("lwr4")
    q_pick = np.asarray(q_pick, dtype=float)
    n = plant.num_positions(arm_instance)
    if q_pick.shape != (n,) or not np.all(np.isfinite(q_pick)):
        raise ValueError(f"payload_pose_for_grasp(): q_pick must be {n} finite positions, "
                         f"got shape {q_pick.shape}")
    context = plant_context.Clone()
    plant.SetPositions(context, arm_instance, q_pick)
    return grasp_frame.CalcPoseInWorld(context) @ X_GO


def _add_carriage(plant: MultibodyPlant, gripper_frame: Frame, X_GO: RigidTransform,
                  own_instance: bool) -> list:
    """Six joints (x, y, z prismatic; z, y, x revolute) from X_GO on the gripper, with 1 g
    links; locked at run time, they only place the weld where the payload was grasped."""
    # In the hand's model instance, or (``own_instance``) in one of its own, so that an arm
    # whose file holds its hand too keeps only its own joints in its instance's state.
    instance = gripper_frame.model_instance()
    if own_instance:
        name, k = "grasp_carriage", 1
        while plant.HasModelInstanceNamed(name):
            k += 1
            name = f"grasp_carriage_{k}"
        instance = plant.AddModelInstance(name)
    parent = plant.AddFrame(FixedOffsetFrame("grasp_carriage_origin", gripper_frame, X_GO))
    link_inertia = SpatialInertia.SolidSphereWithMass(1e-3, 0.005)
    joints = []
    axes = [("x", [1, 0, 0], PrismaticJoint), ("y", [0, 1, 0], PrismaticJoint),
            ("z", [0, 0, 1], PrismaticJoint), ("yaw", [0, 0, 1], RevoluteJoint),
            ("pitch", [0, 1, 0], RevoluteJoint), ("roll", [1, 0, 0], RevoluteJoint)]
    for name, axis, kind in axes:
        link = plant.AddRigidBody(f"grasp_carriage_{name}", instance, link_inertia)
        joint = plant.AddJoint(kind(f"grasp_carriage_{name}", parent, link.body_frame(),
                                    np.array(axis, dtype=float)))
        joints.append(joint)
        parent = link.body_frame()
    return joints


def _check_plant(plant) -> None:
    if not isinstance(plant, MultibodyPlant):
        raise TypeError(f"WeldGrasp: plant must be a MultibodyPlant, got {type(plant).__name__}")
    if plant.is_finalized():
        raise ValueError("WeldGrasp: build it before plant.Finalize() "
                         "(Drake adds constraints only to an unfinalized plant)")
    if not plant.time_step() > 0:
        raise ValueError("WeldGrasp: the plant is continuous; weld constraints need a discrete "
                         "plant (time_step > 0) with the SAP solver")
    if plant.get_discrete_contact_solver() != DiscreteContactSolver.kSap:
        raise ValueError(
            "WeldGrasp: weld constraints need the SAP solver, the plant uses "
            f"{plant.get_discrete_contact_solver()}; call plant.set_discrete_contact_approximation"
            "(DiscreteContactApproximation.kLagged) (Drake's default) or kSap first")
