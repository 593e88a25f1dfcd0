"""Composition of ProMPs along a desired path (Oikonomou et al. 2023, Sections 3.4-3.5):
segmentation into conditioning points, the LP of eqs (1)-(3), blending (4), replanning (5),
and the transfer of the timing to actuation space; the scores of an executed path (Table 1)."""

from .lp import compose_velocity
from .plan import (Activation, ComposedPlan, PointPlan, actuation_plan, actuation_promps,
                   blended, compose_point, task_plan, transition_weights)
from .planner import PlannerState, ProMPPlanner
from .scores import executed_velocity, path_distance, point_errors
from .segmentation import add_intermediate, change_points, periodic_phases

__all__ = ["compose_velocity", "Activation", "ComposedPlan", "PointPlan", "actuation_plan",
           "actuation_promps", "compose_point", "task_plan", "transition_weights", "blended",
           "add_intermediate", "change_points", "periodic_phases", "ProMPPlanner",
           "PlannerState", "executed_velocity", "path_distance", "point_errors"]
