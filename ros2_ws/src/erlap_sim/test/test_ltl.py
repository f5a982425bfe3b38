"""LTL progression (erlap_sim/ltl.py), the TRAPs guidance of every task (reward modes '<mode>+ltl'), and the
progress every episode reports."""

import os
import subprocess
import sys

import numpy as np
import pytest
from erlap_core.experience import LTL_GUIDANCE, roll_out
from erlap_sim.embedded import EmbeddedEnv, oracle_choice, play
from erlap_sim.env import LTL_PROGRESS_REWARD
from erlap_sim.ltl import Progression, parse, progress, propositions
from erlap_sim.tasks import TASKS
from erlap_sim.tasks.base import GRASP, REACH, RELEASE, box_yaw, field, pose

STACK = 'F(grasped & F(lifted & F(above & F on)))'


def test_parse_reads_the_operators_with_their_precedence():
    assert parse('a | b & c') == ('or', ('prop', 'a'), ('and', ('prop', 'b'), ('prop', 'c')))
    assert parse('!a U b & X c') == ('and', ('until', ('not', ('prop', 'a')), ('prop', 'b')), ('next', ('prop', 'c')))
    assert parse('G(F true)') == ('always', ('eventually', True))
    assert propositions(parse(STACK)) == {'grasped', 'lifted', 'above', 'on'}
    for bad in ('a &', '(a', 'a b', 'F', 'a & $'):
        with pytest.raises(ValueError, match='bad formula'):
            parse(bad)


def test_progression_follows_the_semantics_of_each_operator():
    a, b = ('prop', 'a'), ('prop', 'b')
    assert progress(a, {'a'}) is True and progress(a, set()) is False
    assert progress(('not', a), {'a'}) is False
    assert progress(('next', a), set()) == a                        # X a: a from the next step on
    assert progress(('eventually', a), set()) == ('eventually', a)  # still to come
    assert progress(('eventually', a), {'a'}) is True
    assert progress(('always', a), {'a'}) == ('always', a) and progress(('always', a), set()) is False
    until = ('until', a, b)
    assert progress(until, {'a'}) == until and progress(until, {'b'}) is True and progress(until, set()) is False


def test_a_sequential_task_progresses_stage_by_stage_and_not_out_of_order():
    formula = parse(STACK)
    stages = [formula]
    for now in ({'lifted'}, {'grasped'}, {'on'}, {'lifted'}, {'above'}, {'on'}):    # 'on' too early counts nothing
        stages.append(progress(stages[-1], now))
    assert stages[-1] is True
    flow = Progression(formula)
    shares = [flow.progress_share(f) for f in stages]
    assert shares == [0.0, 0.0, 0.25, 0.25, 0.5, 0.75, 1.0]
    assert set(stages) <= set(flow.states) and len(flow.states) == 5        # finite: one formula per stage


def test_a_conjunction_of_two_sequences_can_be_met_in_either_order():
    formula = parse('F(a & F b) & F(c & F d)')
    for order in (['a', 'b', 'c', 'd'], ['c', 'd', 'a', 'b'], ['a', 'c', 'd', 'b']):
        f = formula
        for p in order:
            f = progress(f, {p})
        assert f is True, order
    assert len(Progression(formula).states) <= 9


@pytest.mark.parametrize('task', sorted(TASKS))
def test_every_task_s_oracle_progresses_its_formula_to_true(task):
    """The formula and propositions beside each task's reward: its scripted oracle meets every subgoal in
    order, the observation shows where the episode is, and the progress reward sums to its whole."""
    plain_mode = 'dense' if TASKS[task].dense else 'sparse'
    mode = plain_mode + LTL_GUIDANCE
    env = EmbeddedEnv(task, mode)
    layout = {f.name: f for f in env.spec.observation_layout}
    onehot = layout['ltl_state']
    assert onehot.start + onehot.size == env.spec.observation_dim
    plain = EmbeddedEnv(task, plain_mode)
    for seed in range(3):
        guided, base = play(env, seed), play(plain, seed)
        assert guided.success and env.env.formula is True, (task, seed, env.env.formula)
        assert guided.fitness == pytest.approx(base.fitness + LTL_PROGRESS_REWARD, abs=1e-6)
        final = env.env.observation[onehot.start:]
        assert final.sum() == 1 and np.argmax(final) == env.env.progression.index[True]


def test_the_one_hot_numbers_each_task_s_formulas_alike_in_every_process():
    """The sim that trained a policy and the evaluator that runs it are other processes, each with its own
    string hash seed: the numbering must not hang on it, or the one-hot means another stage there."""
    formulas = sorted({TASKS[task].formula for task in TASKS})
    here = [Progression(parse(f)).states for f in formulas]
    script = ('import sys; from erlap_sim.ltl import Progression, parse\n'
              'print(repr([Progression(parse(f)).states for f in sys.argv[1:]]))')
    for seed in ('1', '2', '3'):
        out = subprocess.run([sys.executable, '-c', script, *formulas], capture_output=True, text=True, check=True,
                             env={**os.environ, 'PYTHONHASHSEED': seed}).stdout
        assert out.strip() == repr(here), f'PYTHONHASHSEED={seed} numbers the formulas otherwise'


@pytest.mark.parametrize('task', sorted(TASKS))
def test_every_reward_mode_reports_how_far_the_oracle_got_along_the_formula(task):
    """Without the guidance the formula still progresses, out of the observation and the reward: each
    primitive's outcome says how far the episode is (what the evolver's rank progress reads), never back,
    and 1 at the goal."""
    env = EmbeddedEnv(task, 'dense' if TASKS[task].dense else 'sparse')
    assert 'ltl_state' not in {f.name for f in env.spec.observation_layout}
    shares = []
    record = roll_out(env, oracle_choice(env), lambda _: None, 'play-0', 0,
                      on_step=lambda out: shares.append(out.progress))
    assert record.success and record.progress == shares[-1] == 1.0
    assert shares == sorted(shares) and all(0.0 <= s <= 1.0 for s in shares), shares
    assert env.reset(1)[0] is not None and env.env.progress == 0.0          # a new episode starts the formula again


def test_a_success_meets_the_formula_whichever_stages_the_primitives_end_states_showed():
    """A primitive can pass a stage between two end states (stack: grasp, then a release that drops cube A
    onto B, with A never "carried" at a primitive's end): the goal still completes the formula, so the
    progress is 1 and TRAPs' guidance pays its whole."""
    env = EmbeddedEnv('lift', 'sparse' + LTL_GUIDANCE)
    env.env.task.propositions = lambda data: set()          # no end state shows a stage
    shares = []
    record = roll_out(env, oracle_choice(env), lambda _: None, 'play-0', 0,
                      on_step=lambda out: shares.append(out.progress))
    assert record.success and shares[:-1] == [0.0] * (len(shares) - 1) and shares[-1] == 1.0
    assert env.env.formula is True and record.fitness == pytest.approx(1.0 + LTL_PROGRESS_REWARD, abs=1e-6)


def test_a_cube_a_release_drops_into_the_bin_meets_a_third_of_cleanup_s_formula():
    """The learned cleanup policies carry a grasped cube to the bin within the release primitive: the stage
    is the cube in the bin, whichever primitive ended there."""
    env = EmbeddedEnv('cleanup', 'dense')
    obs = env.reset(0)[0]
    cube, quat = field(env.env, obs, 'cube_a_pos'), field(env.env, obs, 'cube_a_quat')
    spot = field(env.env, obs, 'bin_pos') + [0.04, 0, 0.06]
    grasped = env.step(*pose(env.env, GRASP, cube, box_yaw(quat)))
    dropped = env.step(*pose(env.env, RELEASE, spot, 0.0))
    assert grasped.progress == 0.0 and env.env.task.propositions(env.env.data) == {'in_bin_a'}
    assert not dropped.success and dropped.progress == pytest.approx(1 / 3)     # F in_bin_a of three stages


@pytest.mark.parametrize('task', ['lift', 'put_into_drawer'])
def test_closed_fingers_pressed_onto_the_object_from_above_do_not_grasp_it(task):
    """Both pads touch a cube that the closed fingers press from above (robosuite's grasp test holds), but
    nothing is between them: the formula's grasped stays false and the progress at 0. A population ranked by
    progress once kept only such presses and never carried the cube. The oracle's grasp holds it."""
    env = EmbeddedEnv(task, 'sparse')
    obs, _ = env.reset(0)
    sim, task_ = env.env, env.env.task
    cube, yaw = field(sim, obs, 'cube_pos'), box_yaw(field(sim, obs, 'cube_quat'))
    env.step(*pose(sim, GRASP, cube + [0.12, 0.0, 0.0], yaw))                 # closes on nothing
    out = env.step(*pose(sim, REACH, cube + [0.0, 0.0, 0.02], yaw))           # pads onto the top face
    assert task_.grasped(sim.data, task_.carried_geoms) and sim.controller.gripper_width() < 0.001
    assert 'grasped' not in task_.propositions(sim.data) and out.progress == 0.0
    obs, _ = env.reset(0)
    out = env.step(*next(sim.task.oracle(sim, obs)))                          # the oracle's grasp
    assert task_.held(sim.data, task_.carried_geoms) and out.progress > 0.0
