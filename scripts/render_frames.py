"""Render one third-person frame per scenario category (after a few seconds of a = 0) into docs/img/."""
import sys

import cv2
import numpy as np

import hrc_bench  # noqa: F401  (registers the ids)
import gymnasium

OUT = sys.argv[1] if len(sys.argv) > 1 else "docs/img"
for sid in ("HRC-S11-v0", "HRC-S21-v0", "HRC-S33-v0"):
    env = gymnasium.make(sid, render_mode="rgb_array", human="leader", config={"render_size": [640, 420]})
    env.reset(seed=0)
    for _ in range(2):
        _, _, term, trunc, _ = env.step(np.zeros(11, np.float32))
        if term or trunc:
            break
    frame = env.render()
    path = f"{OUT}/{sid}.png"
    cv2.imwrite(path, cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    print(path)
    env.close()
