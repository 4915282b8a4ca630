"""OSP — orientation-sensitive pushing of a caster-mounted cart (S11 alignment, S12 turnaround, S13 corner entry).

The cart: a 1.0 × 0.6 × 0.9 m trolley of 20 kg on swivel casters (modelled as floor friction 0.04, so a
push of ~8 N keeps it rolling). The G1 pushes at the rear handle (top edge, 0.9 m above the floor), facing
forward; the human steers at the front, walking forward with the handle behind them. Tilt is undefined for a
pushed object, so α̇ is not reported and the reward's tilt term vanishes (SPEC.md §4).
"""
import math

from hrc_bench.scenario import ObjectSpec, Pose2D, ScenarioSpec, Wall

from ._geometry import (G1_HALF_WIDTH, G1_REACH, HUMAN_BEHIND, HUMAN_HALF_WIDTH, corridor, place,
                        segment_wall)

CART = ObjectSpec(kind="cart", size=(1.0, 0.6, 0.9), mass=20.0, carry_height=0.45, floor_friction=0.04)
_G1 = place((-0.48 - G1_REACH, 0.0), 0.0, G1_REACH, G1_HALF_WIDTH, z=0.45)
_HUMAN = place((0.48 - HUMAN_BEHIND, 0.0), 0.0, HUMAN_BEHIND, HUMAN_HALF_WIDTH, z=0.45)

S11 = ScenarioSpec(
    id="HRC-S11-v0", category="OSP", name="alignment",
    description="Push the cart 3 m and dock it at a heading 20° off the start, against a dock wall.",
    object=CART, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(3.0, 0.6, math.radians(20)),
    goal_pos_tol=0.25, goal_yaw_tol=math.radians(10), time_limit=40.0, g1=_G1, human=_HUMAN,
    walls=(segment_wall((3.0 + 1.5 * math.cos(math.radians(20)) - 1.2 * math.sin(math.radians(20)),
                         0.6 + 1.5 * math.sin(math.radians(20)) + 1.2 * math.cos(math.radians(20))),
                        (3.0 + 1.5 * math.cos(math.radians(20)) + 1.2 * math.sin(math.radians(20)),
                         0.6 + 1.5 * math.sin(math.radians(20)) - 1.2 * math.cos(math.radians(20)))),),
    arena=(-3.0, 6.0, -3.0, 4.0), yaw_matters=True,
)

S12 = ScenarioSpec(
    id="HRC-S12-v0", category="OSP", name="turnaround",
    description="Push the cart out, turn it round and bring it back 2 m to the side, heading reversed.",
    object=CART, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(0.0, 2.2, math.pi),
    goal_pos_tol=0.30, goal_yaw_tol=math.radians(15), time_limit=60.0, g1=_G1, human=_HUMAN,
    walls=(Wall(center=(-2.6, 1.1), size=(0.1, 4.0)),),
    arena=(-3.0, 5.0, -2.5, 5.0), yaw_matters=True,
    partner_shift=0.4,
)

S13 = ScenarioSpec(
    id="HRC-S13-v0", category="OSP", name="corner entry",
    description="Push the cart along a 2 m corridor and into the bay round a 90° corner, heading into the bay.",
    object=CART, start=Pose2D(0.0, 0.0, 0.0), goal=Pose2D(3.0, 2.2, math.pi / 2),
    goal_pos_tol=0.30, goal_yaw_tol=math.radians(15), time_limit=60.0, g1=_G1, human=_HUMAN,
    walls=corridor([(-2.0, 0.0), (3.0, 0.0), (3.0, 4.0)], width=2.0, closed_start=True),
    arena=(-2.5, 4.5, -1.5, 4.5), yaw_matters=True,
)
