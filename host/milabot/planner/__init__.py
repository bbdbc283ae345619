"""The build planner: structure -> feeds, sequence, stairs, paths, schedule -> step programs.

One module per concept (docs/planner.md):
robot_model (the robot as data), timing (durations), feeds (feeds and the partition),
boxes (a box of 4x2x2 blocks for --box), sequence (per-robot build order), poses (the lattice
world and robot stances), astar (paths over poses), stairs (temporary stairs), carrying (which
blocks ride together), multi (several robots: time, reservations, syncs), programs (timelines ->
StepProgram), plan (the whole chain), simulate (replay and check a plan).
"""

from .plan import PlanResult, make_plan

__all__ = ["PlanResult", "make_plan"]
