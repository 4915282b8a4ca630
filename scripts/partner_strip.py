"""A strip of frames of three partner models in one scenario (docs/img/partners_S33.png).

Rows: partners; columns: simulated time. The G1 runs the nominal controller (a = 0) with oracle anchors.
"""
import sys

import cv2
import numpy as np

import hrc_bench

SCENARIO = sys.argv[1] if len(sys.argv) > 1 else "HRC-S33-v0"
PARTNERS = ("leader", "hesitant", "drifter")
TIMES = (0.5, 5.0, 10.0, 15.0)
rows = []
for partner in PARTNERS:
    env = hrc_bench.parallel_env(SCENARIO, human=partner, learners=("g1",), render_mode="rgb_array",
                                 config={"render_size": [320, 240]})
    env.reset(seed=0)
    frames, t = [], 0.0
    for target in TIMES:
        while t < target and env.agents:
            _, _, term, trunc, info = env.step({"g1": np.zeros(11, np.float32)})
            t = info["g1"]["t"]
        f = cv2.cvtColor(env.render(), cv2.COLOR_RGB2BGR)
        cv2.putText(f, f"{partner}  t={t:.1f}s", (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (20, 20, 20), 2)
        frames.append(f)
    rows.append(np.hstack(frames))
    env.close()
out = f"docs/img/partners_{SCENARIO.split('-')[1]}.png"
cv2.imwrite(out, np.vstack(rows))
print(out)
