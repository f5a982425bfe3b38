"""Unit tests of roll_out, the one episode loop of the learner and the evolver (no ROS)."""

from dataclasses import replace

import numpy as np
import pytest
from erlap_core.experience import CAP_EXCEEDED, ActionSpace, EnvInfo, StepOutcome, roll_out

INFO = EnvInfo('count', 'dense', 'primitives', 1, ActionSpace((0,), (1,)), (10,), 50)


class CountingEnv:
    """An episode stream whose observation counts primitives; it ends (terminal) at ``end`` and refuses
    the ``refuse``-th primitive."""

    def __init__(self, end=None, refuse=None, cap_at=None):
        self.end, self.refuse, self.cap_at, self.n = end, refuse, cap_at, 0

    def reset(self, seed):
        self.n = 0
        return np.zeros(1, np.float32), INFO

    def step(self, ptype, params, while_waiting=None):
        if self.n == self.refuse:
            return StepOutcome(np.full(1, self.n, np.float32), 0.0, False, False, False, 0, 10 * self.n, 3, 'no')
        if self.n == self.cap_at:
            return StepOutcome(np.full(1, self.n, np.float32), 0.0, False, False, True, 0, 10 * self.n,
                               CAP_EXCEEDED, 'cap')
        self.n += 1
        done = self.n == self.end
        return StepOutcome(np.full(1, self.n, np.float32), 0.1, done, done, False, 10, 10 * self.n)


def run(env, primitives=5):
    emitted = []
    record = roll_out(env, lambda obs, length: (0, np.zeros(1)) if obs[0] < primitives else None,
                      emitted.append, 'ep', 7, 'p_s')
    return record, emitted


def test_every_transition_is_emitted_once_with_its_final_flags():
    record, emitted = run(CountingEnv(end=3))
    assert [e.step for e in emitted] == [0, 1, 2] and len(record.primitives) == 3
    assert [(e.terminal, e.truncated) for e in emitted] == [(False, False), (False, False), (True, False)]
    assert [float(s[0]) for s in record.states] == [0, 1, 2]          # the state each primitive started from
    assert record.success and record.fitness == pytest.approx(0.3) and record.execution_length == 30
    assert record.terminal
    assert {e.source for e in emitted} == {'p_s'} and record.seed == 7


def test_an_episode_the_chooser_ends_is_closed_by_a_truncated_last_transition():
    record, emitted = run(CountingEnv(), primitives=2)
    assert [(e.terminal, e.truncated) for e in emitted] == [(False, False), (False, True)]
    assert not record.failure and not record.success and not record.terminal and not record.lost
    record.progress = 1 / 3
    assert record.progress_earned == record.progress               # not lost: the share it met


def test_a_refused_primitive_sets_the_failure_and_keeps_what_ran():
    record, emitted = run(CountingEnv(refuse=2))
    assert record.failure.startswith('the executor refused a primitive (code 3)')
    assert len(emitted) == 2 and emitted[-1].truncated


def test_the_cap_ends_the_episode_without_a_failure():
    record, emitted = run(CountingEnv(cap_at=4))
    assert not record.failure and len(emitted) == 4 and emitted[-1].truncated and not record.terminal


def test_an_object_lost_ends_the_episode_terminal_without_success():
    class Lost(CountingEnv):
        def step(self, *args, **kwargs):
            out = super().step(*args, **kwargs)
            return replace(out, terminal=True, progress=2 / 3) if self.n == 2 else out
    record, emitted = run(Lost())
    assert record.terminal and not record.success and not record.failure and record.lost
    assert record.progress == pytest.approx(2 / 3) and record.progress_earned == 0.0   # knocked off: none
    assert len(emitted) == 2 and emitted[-1].terminal and not emitted[-1].truncated


def test_a_lost_executor_is_a_failure():
    class Gone(CountingEnv):
        def step(self, *args, **kwargs):
            raise ConnectionError('step_primitive: no answer within 10 s')
    record, emitted = run(Gone())
    assert record.failure == 'step_primitive: no answer within 10 s' and emitted == []
