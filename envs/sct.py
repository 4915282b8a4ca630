"""SCT — spatially-confined transport of a carried table (S21 narrow gate, S22 S-path, S23 U-path).

The table: 1.2 × 0.6 × 0.05 m, 8 kg, carried level at 0.9 m. The G1 holds the rear edge facing forward; the
human leads at the front, walking forward with the table behind them (a stretcher carry). Corridors are 1.8 m
wide and the gate 1.0 m (SPEC.md §6: doors 0.8–1.2 m, corridors 1.2–2 m).
"""
from hrc_bench.scenario import ObjectSpec, Pose2D, ScenarioSpec

from ._geometry import (G1_HALF_WIDTH, G1_REACH, HUMAN_BEHIND, HUMAN_HALF_WIDTH, corridor, place,
                        segment_wall)

TABLE = ObjectSpec(kind="box", size=(1.2, 0.6, 0.05), mass=8.0, carry_height=0.9)
_G1 = place((-0.55 - G1_REACH, 0.0), 0.0, G1_REACH, G1_HALF_WIDTH, z=0.0)
_HUMAN = place((0.55 - HUMAN_BEHIND, 0.0), 0.0, HUMAN_BEHIND, HUMAN_HALF_WIDTH, z=0.0)

_GATE_Y, _GATE_W = 0.6, 1.0
S21 = ScenarioSpec(
    id="HRC-S21-v0", category="SCT", name="narrow gate",
    description="Carry the table through a 1.0 m gate set 0.6 m off the start line, then on to the goal.",
    object=TABLE, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(5.0, 0.0, 0.0),
    goal_pos_tol=0.30, goal_yaw_tol=None, time_limit=45.0, g1=_G1, human=_HUMAN,
    walls=(segment_wall((2.5, _GATE_Y + _GATE_W / 2 + 0.05), (2.5, 3.0)),
           segment_wall((2.5, _GATE_Y - _GATE_W / 2 - 0.05), (2.5, -3.0))),
    arena=(-2.0, 7.0, -3.0, 3.0),
)

S22 = ScenarioSpec(
    id="HRC-S22-v0", category="SCT", name="S-shaped path",
    description="Carry the table along a 1.8 m corridor with a left and then a right 90° bend.",
    object=TABLE, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(4.6, 2.6, 0.0),
    goal_pos_tol=0.30, goal_yaw_tol=None, time_limit=75.0, g1=_G1, human=_HUMAN,
    walls=corridor([(-2.0, 0.0), (2.0, 0.0), (2.0, 2.6), (6.0, 2.6)], width=1.8, closed_start=True),
    arena=(-2.5, 6.5, -1.5, 4.0),
)

S23 = ScenarioSpec(
    id="HRC-S23-v0", category="SCT", name="U-shaped path",
    description="Carry the table along a 1.8 m corridor that turns back on itself (180° in two bends).",
    object=TABLE, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(0.0, 2.8, 3.14159),
    goal_pos_tol=0.30, goal_yaw_tol=None, time_limit=90.0, g1=_G1, human=_HUMAN,
    walls=corridor([(-2.0, 0.0), (2.6, 0.0), (2.6, 2.8), (-2.0, 2.8)], width=1.8, closed_start=True),
    arena=(-2.5, 4.0, -1.5, 4.3),
)
