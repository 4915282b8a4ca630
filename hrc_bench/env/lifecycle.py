"""The life cycle of one env, and the typed errors that say what to do (errors.py).

never reset ──reset()──► running ──terminal step──► over ──reset()──► running …;  close() from anywhere.

A step with no episode running raises ``ResetNeededError`` (never reset) or ``EpisodeOverError`` (over);
any call but ``close()`` after ``close()`` raises ``EnvClosedError``. Whether an episode is over, how it
ended and at which step is the task's to say (``task.done``, ``task.failure``, ``task.steps``).
"""
from __future__ import annotations

from hrc_bench.errors import EnvClosedError, EpisodeOverError, ResetNeededError


class Lifecycle:
    """The state of the env ``name`` (a scenario id) whose episodes ``task`` judges
    (:class:`~hrc_bench.task.transport.TransportTask`). ``started``: an episode was ever reset; ``closed``."""

    def __init__(self, name: str, task):
        self.name, self.task = name, task
        self.started = self.closed = False

    def start(self) -> None:
        """An episode was reset."""
        self.started = True

    def close(self) -> bool:
        """Mark the env closed; True the first time (the caller then releases its resources)."""
        first, self.closed = not self.closed, True
        return first

    def require_open(self, call: str) -> None:
        """Raise :class:`EnvClosedError` if ``close()`` was called; ``call`` names the attempt (``"step()"``)."""
        if self.closed:
            raise EnvClosedError(f"{call} on a closed {self.name} env: close() released its physics "
                                 "server; make a new env (gymnasium.make / hrc_bench.parallel_env)")

    def require_reset(self, call: str) -> None:
        """:meth:`require_open`, then :class:`ResetNeededError` if no episode was ever reset."""
        self.require_open(call)
        if not self.started:
            raise ResetNeededError(f"{call} before reset(); call reset() to start an episode")

    def require_running(self, call: str = "step()") -> None:
        """:meth:`require_reset`, then :class:`EpisodeOverError` if the episode has ended."""
        self.require_reset(call)
        task = self.task
        if task.done:
            end = "truncated" if task.failure == "timeout" else "terminated"
            raise EpisodeOverError(f"{call} after the episode ended ({end}: {task.failure or 'success'}) at step "
                                   f"{task.steps}; call reset() to start a new episode")
