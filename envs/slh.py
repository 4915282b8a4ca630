"""SLH — super-long object handling (S31 facing mode, S32 lateral shuffle, S33 pivoting).

The object: a 3.0 × 0.3 × 0.05 m board of 6 kg carried level at 0.9 m, one partner near each end.
S31: the partners face each other and the G1 walks backward. S32: both stand on the same long side and
step sideways along a 1.5 m corridor. S33: forward carry round a 90° corner of a 2.2 m L-corridor, where the
board must pivot.
"""
import math

from hrc_bench.scenario import ObjectSpec, Pose2D, ScenarioSpec

from ._geometry import (G1_HALF_WIDTH, G1_REACH, HUMAN_BEHIND, HUMAN_HALF_WIDTH, HUMAN_REACH, corridor,
                        place)

BOARD = ObjectSpec(kind="long", size=(3.0, 0.3, 0.05), mass=6.0, carry_height=0.9)
_END = 1.42  # grasp line distance from the CoM along the board [m]

S31 = ScenarioSpec(
    id="HRC-S31-v0", category="SLH", name="facing mode",
    description="Carry the board 4 m facing each other: the G1 leads walking backward, the human follows.",
    object=BOARD, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(4.0, 0.0, 0.0),
    goal_pos_tol=0.30, goal_yaw_tol=None, time_limit=45.0,
    g1=place((_END + G1_REACH, 0.0), math.pi, G1_REACH, 0.12, z=0.0),
    human=place((-_END - HUMAN_REACH, 0.0), 0.0, HUMAN_REACH, 0.12, z=0.0),
    walls=corridor([(-3.0, 0.0), (8.0, 0.0)], width=1.6),
    arena=(-3.0, 8.0, -1.5, 1.5),
    partner_shift=0.15,
)

S32 = ScenarioSpec(
    id="HRC-S32-v0", category="SLH", name="lateral shuffle",
    description="Both partners on one long side, facing the board, side-step 4 m along a 1.5 m corridor.",
    object=BOARD, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(4.0, 0.0, 0.0),
    goal_pos_tol=0.30, goal_yaw_tol=None, time_limit=50.0,
    g1=place((-1.0, -0.10 - G1_REACH), math.pi / 2, G1_REACH, G1_HALF_WIDTH, z=0.0),
    human=place((1.0, -0.10 - HUMAN_REACH), math.pi / 2, HUMAN_REACH, HUMAN_HALF_WIDTH, z=0.0),
    walls=corridor([(-3.5, -0.2), (8.5, -0.2)], width=1.5),
    arena=(-3.5, 8.5, -1.5, 1.2),
)

S33 = ScenarioSpec(
    id="HRC-S33-v0", category="SLH", name="pivoting",
    description="Carry the board forward round the 90° corner of a 2.2 m L-corridor, pivoting it to +y.",
    object=BOARD, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(3.0, 3.4, math.pi / 2),
    goal_pos_tol=0.35, goal_yaw_tol=math.radians(20), time_limit=100.0,
    g1=place((-_END - G1_REACH, 0.0), 0.0, G1_REACH, 0.12, z=0.0),
    human=place((_END - HUMAN_BEHIND, 0.0), 0.0, HUMAN_BEHIND, 0.12, z=0.0),
    walls=corridor([(-3.5, 0.0), (3.0, 0.0), (3.0, 5.5)], width=2.2, closed_start=True),
    arena=(-3.5, 4.5, -1.5, 5.5), yaw_matters=True,
    partner_shift=-0.5,
)
