"""Typed outcomes of the planner's inner loops (potentials, escape path, settling), decided once, tested by value.

The loops return a :class:`Segment` member, never a string: :class:`~quad_control.planning.planner.APPlanner2D`
maps it to a :class:`~quad_control.planning.planner.PlanStatus` with :meth:`Segment.plan_failure` and writes
the human-readable reason itself.
"""
from __future__ import annotations

import enum


class Segment(enum.Enum):
    """How one loop of a segment ended (the value is the text used in a plan's reason)."""

    REACHED = 'reached'
    """The goal pose (or, for settling, zero rates) is reached."""
    STUCK = 'stuck in a local minimum'
    """The potentials stalled away from the goal (section 2.2): an escape is due."""
    DONE = 'escape path done'
    """The escape polyline's end is reached."""
    LOST = 'the escape path could not be followed'
    """The escape polyline's end was not reached within its step allowance."""
    MINIMUM_PERSISTS = 'local minimum persists after escapes over the whole map'
    NO_ESCAPE = 'no escape from the local minimum'
    STEP_BOUND = 'step bound maxSteps reached'
    TIME_BOUND = 'time bound maxPlanTime reached'

    @property
    def bounded(self) -> bool:
        """True when the request's budget (maxSteps, maxPlanTime) ended the loop."""
        return self in (Segment.STEP_BOUND, Segment.TIME_BOUND)
