"""One arm, several sessions: the arm serves one episode at a time, and the sessions take turns.

A session holds the arm from its reset until its episode ends (a terminal or truncated step, or one that
refused with the episode over). Another session's reset meanwhile is refused (``ARM_BUSY``) and that
session joins the queue; its client asks again until it gets the arm. When the arm comes free, it goes
to the session that has waited longest, so a learner that resets the moment its episode ends cannot
starve the evolver. A holder or a waiter that has not asked anything for ``idle_timeout`` s (its client
died) loses its place. Plain Python, no rclpy: the driver node calls it from its callbacks.
"""

from __future__ import annotations

import threading
import time


class ArmLease:
    def __init__(self, idle_timeout: float = 30.0, clock=time.monotonic):
        if not idle_timeout > 0:
            raise ValueError(f'arm_idle_timeout must be positive, got {idle_timeout}')
        self.idle_timeout, self.clock = idle_timeout, clock
        self.holder: str | None = None
        self._last_heard: dict[str, float] = {}      # the holder's and the waiters' last request
        self._queue: list[str] = []                  # waiting sessions, longest first
        self._lock = threading.Lock()

    def acquire(self, session: str) -> str | None:
        """A reset of ``session``: None if it now holds the arm, else the session that holds or gets it next.
        A reset by the holder itself ends its episode and starts another, unless a session is waiting."""
        with self._lock:
            now = self.clock()
            self._last_heard[session] = now
            self._forget_silent(now)
            if self.holder == session:
                self.holder = None
            if self.holder is None and (not self._queue or self._queue[0] == session):
                self.holder = session
                if self._queue:
                    self._queue.pop(0)
                return None
            if session not in self._queue:
                self._queue.append(session)
            return self.holder or self._queue[0]

    def heard(self, session: str) -> None:
        """Any request of ``session`` (its steps): it is alive."""
        with self._lock:
            self._last_heard[session] = self.clock()

    def release(self, session: str) -> None:
        """``session``'s episode is over: the arm is free for the longest waiter."""
        with self._lock:
            if self.holder == session:
                self.holder = None

    def _forget_silent(self, now: float) -> None:
        alive = {s for s, t in self._last_heard.items() if now - t <= self.idle_timeout}
        if self.holder is not None and self.holder not in alive:
            self.holder = None
        self._queue = [s for s in self._queue if s in alive]
        self._last_heard = {s: t for s, t in self._last_heard.items() if s in alive}
