"""The arm lease: one episode at a time, turns in order of waiting, and a silent session losing its place."""

import pytest
from erlap_driver_skeleton.lease import ArmLease


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_a_reset_waits_for_the_other_session_s_episode_to_end():
    lease = ArmLease()
    assert lease.acquire('learner') is None
    assert lease.acquire('evolver') == 'learner'      # refused while the learner's episode runs
    lease.heard('learner')
    assert lease.acquire('evolver') == 'learner'
    lease.release('learner')
    assert lease.acquire('evolver') is None and lease.holder == 'evolver'


def test_the_arm_goes_to_the_session_that_waited_longest():
    lease = ArmLease()
    lease.acquire('learner')
    assert lease.acquire('evolver') == 'learner'
    lease.release('learner')
    assert lease.acquire('learner') == 'evolver'      # resetting the moment its episode ended: not its turn
    assert lease.acquire('evolver') is None
    lease.release('evolver')
    assert lease.acquire('learner') is None


def test_a_holder_that_resets_again_keeps_the_arm_unless_someone_waits():
    lease = ArmLease()
    lease.acquire('learner')
    assert lease.acquire('learner') is None           # a reset asked again (its answer was lost)
    assert lease.acquire('evolver') == 'learner'
    assert lease.acquire('learner') == 'evolver'      # the abandoned episode ended; the evolver's turn
    assert lease.acquire('evolver') is None


def test_a_silent_holder_or_waiter_loses_its_place():
    clock = Clock()
    lease = ArmLease(idle_timeout=30.0, clock=clock)
    lease.acquire('learner')
    clock.now = 20.0
    lease.heard('learner')
    assert lease.acquire('evolver') == 'learner'
    clock.now = 51.0                                  # the learner's client died 31 s ago
    assert lease.acquire('evolver') is None
    assert lease.acquire('third') == 'evolver'
    clock.now = 90.0                                  # the third gave up; the evolver's episode ended
    lease.release('evolver')
    lease.heard('evolver')
    assert lease.acquire('evolver') is None


def test_the_idle_timeout_must_be_positive():
    with pytest.raises(ValueError, match='arm_idle_timeout'):
        ArmLease(idle_timeout=0)
