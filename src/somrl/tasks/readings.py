"""The open readings of the truck tasks' text (where §5.1 and Appendix A are silent or disagree), and
somrl's choice among them for the shipped tasks: :data:`READINGS` names each reading, its values and
its source; :data:`TASK_READINGS` holds somrl's readings of the simulated tasks. A task takes a reading
through :meth:`somrl.tasks.truck.Task.replace`, as it takes a change of any field."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Reading", "READINGS", "TASK_READINGS"]


@dataclass(frozen=True)
class Reading:
    """One open reading of a task's text: what it reads, where, the values allowed and somrl's
    default (:data:`READINGS`)."""

    name: str
    allowed: str
    default: str
    reads: str
    source: str


READINGS: dict[str, Reading] = {r.name: r for r in (
    Reading("success_test", "'bumper' or 'point'", "bumper",
            "\"the rear of the trailer reaches the goal\": the rear bumper, as wide as the trailer (4.4 in), touching "
            "the goal disc, or the rear point inside it", "§4.1, App. A, §B.1 (the bumper touches the light bulb)"),
    Reading("success_along", "'step-end' or 'path'", "step-end",
            "whether the goal is tested at step ends only or along the path between them", "§4.1, App. A"),
    Reading("target_radius", "a number of inches > 0", "1.5", "the goal disc's radius", "App. A (target radius 1.5 in)"),
    Reading("goal_reference", "'rear', 'middle' or 'hitch'", "rear",
            "the point of the last trailer the goal angle is seen from",
            "§5 (goal angle); App. B (the light tracker on the back of the trailer)"),
    Reading("start_from", "'rear' or 'cab-front'", "rear", "where the start distance is measured from",
            "§5.1 (the rear), §5.2 (the front of the cab)"),
    Reading("partition_hitch", "a number of degrees in (0, 180] or null (the failure bound)", "the hitch limit",
            "the half-range the fixed partition spreads over each hitch angle",
            "§4.1.1 (\"partitioned uniformly\"; range not stated)"),
    Reading("partition_goal", "a number of degrees in (0, 180] or null (the failure bound)",
            "the goal limit, 180 when it wraps", "the half-range the fixed partition spreads over the goal angle",
            "§4.1.1; §4.3.2 (case 2's goal partitions \"twice as far apart\" as case 1's)"),
    Reading("hitch_limit", "a number of degrees in (0, 180]", "90", "the failure bound of every hitch angle",
            "§5.1.1-5.1.2 (90 deg); §5.1.3 states none"),
    Reading("goal_limit", "a number of degrees in (0, 180] or null (no goal failure, the angle wraps)",
            "90 (none in case 2)", "the failure bound of the goal angle", "§5.1.1-5.1.2; §5.1.3 states none"),
    Reading("failure_hitches", "1 up to the number of trailers, or 'all'", "all",
            "which hitch angles the failure test checks", "§4.1 (\"either the hitch angle or the goal angle\")"),
    Reading("start_angle", "5 or 6 (two-trailers)", "6", "the two-trailer start range of every angle, ±degrees",
            "§5.1.3 text (6) and figure captions (5)"),
    Reading("rig_update", "'simultaneous' or 'sequential'", "simultaneous", "the order a program applies A.2 in",
            "App. A.2"),
)}
"""The open readings of the tasks' text (:meth:`Task.replace`; ``--reading NAME=VALUE``)."""

TASK_READINGS: dict[str, dict] = {
    "small-angles": {"target_radius": 3.0},
    "large-angles": {"target_radius": 3.0},
    "two-trailers": {"hitch_limit": 45.0, "start_angle": 5.0},
}
"""somrl's readings of the simulated tasks' open text (:data:`READINGS`), where they differ from
the values the text states or from the first reading of it; ``small_angles(readings={})`` (and
alike) gives the task without them. Chosen in two steps (docs/reproduction.md, docs/calibration.md):

1. **The ceiling test.** No fixed-partition learner can beat the best sign policy over its
   partition (:mod:`somrl.runner.ceiling`). With the goal disc of Appendix A's 1.5 in that policy
   succeeds 71 % of the time on small-angles at 4 units, below the thesis's version 2 (78.0 %); with
   the hitch angles of two trailers failing and partitioned at ±90 deg it succeeds 9 % at 5 units
   and 53 % at 7, below the thesis's 62 % and 65 %. A search over readings (benchmarks/
   ceiling_readings.py) kept those under which no thesis cell of versions 1-2 lies above the
   ceiling: on one trailer a goal disc of 2.25 or 3 in (the bumper as wide as the trailer); on two
   a hitch range of ±45 deg or less, as the failure bound or as the partition's range.
2. **The calibration** (``somrl calibrate``) searched the learner's open parameters jointly with
   those readings and chose the 3 in disc for cases 1-2 and, for case 3, hitch angles failing
   (and so partitioned) past ±45 deg and the figure captions' ±5 deg start angles (the text:
   ±6 deg). §5.1.3 states no failure bound for two trailers; §4.3.2
   sees one trailer jack-knife past 65 deg, and two 16 in trailers behind an 8 in cab fold sooner.
   Appendix A states the 1.5 in radius; the 3 in disc is a reading of "the rear of the trailer
   reaches the goal" that the thesis's own results require of our plant, not a stated value.

The robot task keeps the 1.5 in disc (the light bulb, §B.1) and its ±90 deg."""

