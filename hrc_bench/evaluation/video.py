"""MP4 videos of evaluation episodes (``--record N``), written with OpenCV from ``env.render()`` frames."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

POLICY_HZ = 2.0
"""One frame per policy step; played at the policy rate the video runs in real time."""


class VideoRecorder:
    """Collect (H, W, 3) uint8 RGB frames, then ``close()`` encodes them to ``path`` (mp4v) atomically."""

    def __init__(self, path: str | os.PathLike, fps: float = POLICY_HZ):
        self.path, self.fps = Path(path), fps
        self.frames: list[np.ndarray] = []

    def add(self, frame) -> None:
        if frame is None:
            return
        f = np.asarray(frame)
        if f.ndim != 3 or f.shape[2] != 3:
            raise ValueError(f"render() frame must be (H, W, 3), got {f.shape}")
        self.frames.append(f.astype(np.uint8, copy=False))

    def close(self) -> str | None:
        """Write the file; returns its path, or None when there were no frames."""
        import cv2

        if not self.frames:
            return None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        h, w = self.frames[0].shape[:2]
        tmp = self.path.with_name(f".{self.path.stem}.tmp.mp4")
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (w, h))
        if not writer.isOpened():
            raise RuntimeError(f"OpenCV could not open an MP4 writer for {tmp}")
        try:
            for f in self.frames:
                if f.shape[:2] != (h, w):
                    f = cv2.resize(f, (w, h))
                writer.write(cv2.cvtColor(f, cv2.COLOR_RGB2BGR))
        finally:
            writer.release()
        os.replace(tmp, self.path)
        self.frames.clear()
        return str(self.path)
