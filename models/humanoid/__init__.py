"""A humanoid upper body holding a box with both hands, built with MultibodyPlant's API.

The world of the dual-arm experiment of Gams, Ude and Morimoto (2015), Sec. V: a full-size
humanoid (the Sarcos CB-i, about 1.58 m and 92 kg; Cheng, Hyon, Morimoto et al. 2007) holds
a box between its hands in front of the chest.  The right arm leads, the left arm follows and
learns a coupling term so that the box keeps its pose relative to the hands.

Model (all numbers are fields of :class:`HumanoidDescription`; ``README.md`` has the full
table with sources):

* **Torso** (model instance ``torso``): one rigid body welded to the world, its frame at
  hip height between the hip joints.  World frame: x forward, y to the robot's left, z up,
  origin on the floor.
* **Arms** (model instances ``right_arm`` and ``left_arm``): four revolute joints each, in
  the order of the paper's Fig. 3: shoulder flexion-extension ``sfe``, shoulder
  abduction-adduction ``saa``, humerus rotation ``hr`` and elbow flexion ``eb`` (joint names
  ``right_sfe`` ... ``left_eb``).  The three shoulder axes meet at the glenohumeral joint
  centre; two massless gimbal links carry them.  At q = 0 the arms hang straight down.
  Positive angles are flexion, abduction, internal rotation and elbow flexion on both
  sides, so equal angles give mirror-image poses.  Each joint has one ideal torque
  actuator of the same name (the CB-i is hydraulic and torque-controlled; no rotor inertia
  or gear ratio is modelled).
* **Segments**: lengths are fractions of body height from Drillis and Contini (1966),
  masses, centres of mass and transverse radii of gyration are fractions from Dempster's
  data as tabulated by Winter (2009, Table 4.1), for a body of the CB-i's height and mass.
* **Hands**: a flat plate welded to each forearm.  The wrist is not a joint: the paper
  does not modulate the wrists, and here they are held at the fixed posture that lays the
  palm flat on the box's side at the home pose (:func:`wrist_rotation`).  A frame
  ``right_palm`` / ``left_palm`` sits at the centre of the palm face: x towards the
  fingertips, z the palm's normal, out of the palm.
* **Box** (model instance ``box``, optional): a uniform free body.  Frames
  ``box_right_handle`` and ``box_left_handle`` sit at the centres of its side faces, z
  pointing into the box.  Each palm holds its handle through a
  ``LinearBushingRollPitchYaw`` spring-damper (frame A = palm, frame C = handle): the
  hand-box coupling of the paper's simulated setting, its eq. (5).

Default numbers, for H = 1.58 m and M = 92 kg (Winter 2009, Table 4.1; Drillis and Contini
1966)::

    segment     length [m]       mass [kg]       COM from joint   ρ about COM [m]  radius [m]
    upper arm   0.186 H = 0.294  0.028 M = 2.58  0.436 L = 0.128  0.322 L = 0.0946 0.045*
    forearm     0.146 H = 0.231  0.016 M = 1.47  0.430 L = 0.099  0.303 L = 0.0699 0.040*
    hand plate  0.108 H = 0.171  0.006 M = 0.55  L/2 (uniform)    uniform box      0.085* wide
    torso       0.288 H = 0.455  0.578 M = 53.2  uniform box (welded)              0.20* deep

(* assumed; the hand plate is 0.030* m thick.)  Shoulders 0.818 H = 1.292 m high and
0.259 H = 0.409 m apart; hips 0.530 H = 0.837 m.  Joint limits [°]: sfe −60…180,
saa −45…180, hr −90…70, eb 0…150 (human ranges, AAOS 1965; the 45° of adduction is
assumed).  Box 0.30 × 0.20 × 0.20 m (y × x × z), 1.0 kg (assumed).  Bushings: 1.0e4 N/m
and 140 N·s/m per direction, 50 N·m/rad and 0.8 N·m·s/rad per axis, so the box sags
m g / (2 k) = 0.49 mm and rings at √(2k/m) = 141 rad/s (22.5 Hz, ζ = 0.99), 0.14 rad per
1 ms step.

:data:`HOME` (per arm, identical for both by the mirror convention) holds the box in front
of the chest with the elbows at 90°; there the palms face each other one box width apart
and coincide with the handles, so the bushings are relaxed.  :class:`HandForceSensor`
outputs the bushing's spatial force on a hand, the F₂, M₂ of the paper's eq. (9).

Example::

    from pydrake.systems.framework import DiagramBuilder
    from mpdrake.models import (HumanoidDescription, add_hand_force_sensors,
                                arm_model_plant, make_dual_arm_plant)

    builder = DiagramBuilder()
    world = make_dual_arm_plant(HumanoidDescription(), time_step=1e-3, builder=builder)
    right_sensor, left_sensor = add_hand_force_sensors(builder, world)
    model = arm_model_plant(HumanoidDescription(), "left")   # for InverseDynamicsController
"""

from .description import (ARM_JOINTS, CB_I_HEIGHT, CB_I_MASS, HOME, SIDES, HumanoidDescription,
                          box_pose_at_home, home_positions, palm_pose_at_home, wrist_rotation)
from .plant import DualArmPlant, arm_model_plant, humanoid_arm_robot, make_dual_arm_plant
from .sensor import HandForceSensor, add_hand_force_sensors

__all__ = [
    "CB_I_HEIGHT",
    "CB_I_MASS",
    "ARM_JOINTS",
    "SIDES",
    "HOME",
    "HumanoidDescription",
    "DualArmPlant",
    "make_dual_arm_plant",
    "arm_model_plant",
    "humanoid_arm_robot",
    "home_positions",
    "wrist_rotation",
    "palm_pose_at_home",
    "box_pose_at_home",
    "HandForceSensor",
    "add_hand_force_sensors",
]
