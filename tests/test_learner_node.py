"""System tests of the learner node against the real sim node, as separate processes."""

from __future__ import annotations

import csv
import json
import subprocess
import time

import numpy as np
import pytest
from erlap_nodes import ROOT, load_checkpoint, start_learner, start_sim, wait_exit, wait_for


def test_learner_learns_reach_through_the_real_sim(launch, tmp_path):
    """Fixed seed, 5000 primitives (92 s on 2 cores without bfloat16), then 100 deterministic evaluation episodes.

    The default cap L = 150: with L = 60 a critic that cannot see the time used values "miss, then
    succeed" above succeeding at once (each reach is a third of the horizon) and the policy collapses
    after learning; at L = 150 it measured 100 % at 5,000 and 6,000 primitives on two seeds (embedded)."""
    run = tmp_path / 'run'
    start_sim(launch, cap=150)
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=5000', '-p', 'seed:=1')
    assert wait_exit(learner, 600) == 0, learner.log()[-3000:]
    assert 'success' in learner.log() and 'steps/s' in learner.log()     # the progress line
    result = subprocess.run([str(ROOT / 'scripts/evaluate'), str(run / 'checkpoints/learner.pt'),
                             '--episodes', '100'], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    evaluation = json.loads((run / 'evaluation.json').read_text())
    assert evaluation['episodes'] == 100
    assert evaluation['success_rate'] >= 0.9, evaluation


def test_td3_learns_reach_near_on_atomic_actions_through_the_real_sim(launch, tmp_path):
    """The flat TD3 baseline (algorithm td3, library atomic), fixed seed, 10,000 atomic steps, then 100
    deterministic evaluation episodes. reach_near, since reach's targets lie 37-56 cm from the home pose,
    beyond what 1 - tanh(10 d) can guide an atomic step across (docs/sim.md). Embedded (scripts/bench
    learning), TD3 reached 95-100 % evaluation by 7,500-9,000 steps on seeds 1-3 at L = 30 (episodes of
    a few steps once learned, so many targets are seen) with 1,000 random steps first."""
    run = tmp_path / 'run'
    start_sim(launch, cap=30)
    learner = start_learner(launch, run, '-p', 'task:=reach_near', '-p', 'library:=atomic', '-p', 'algorithm:=td3',
                            '-p', 'warmup_steps:=1000', '-p', 'learning_starts:=1000', '-p', 'total_rl_steps:=10000',
                            '-p', 'seed:=1')
    assert wait_exit(learner, 900) == 0, learner.log()[-3000:]
    assert json.loads((run / 'learner.json').read_text())['learner']['algorithm'] == 'td3'
    result = subprocess.run([str(ROOT / 'scripts/evaluate'), str(run / 'checkpoints/learner.pt'),
                             '--episodes', '100'], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    evaluation = json.loads((run / 'evaluation.json').read_text())
    assert evaluation['episodes'] == 100 and evaluation['success_rate'] >= 0.9, evaluation


def test_learner_publishes_serves_instantiation_and_resumes_exactly(launch, ros, tmp_path):
    from erlap_core.topics import EXPERIENCE_QOS
    from erlap_msgs.msg import LearnerStats, PrimitiveSequence, Transition
    from erlap_msgs.srv import InstantiatePrimitive

    experience, sequences, stats = [], [], []
    ros.node.create_subscription(Transition, '/erlap/experience', experience.append, EXPERIENCE_QOS)
    ros.node.create_subscription(PrimitiveSequence, '/erlap/rl_sequences', sequences.append, EXPERIENCE_QOS)
    ros.node.create_subscription(LearnerStats, '/erlap/learner_stats', stats.append, 10)
    run = tmp_path / 'run'
    start_sim(launch)
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=400', '-p', 'checkpoint_every:=10')

    client = ros.service(InstantiatePrimitive, '/erlap/instantiate_primitive', timeout=60)
    deadline = time.monotonic() + 60
    while True:
        ok = ros.call(client, InstantiatePrimitive.Request(state=[0.1] * 12, type=0))
        if ok.error_code != InstantiatePrimitive.Response.NOT_READY or time.monotonic() > deadline:
            break
        time.sleep(0.2)
    assert ok.error_code == 0 and len(ok.params) == 4 and all(abs(v) <= 1 for v in ok.params)
    open_params = ros.call(client, InstantiatePrimitive.Request(state=[0.1] * 12, type=3, deterministic=True))
    assert len(open_params.params) == 1
    Response = InstantiatePrimitive.Response
    assert ros.call(client, InstantiatePrimitive.Request(state=[0.1] * 12, type=9)).error_code == Response.UNKNOWN_TYPE
    assert ros.call(client, InstantiatePrimitive.Request(state=[0.1] * 5, type=0)).error_code == Response.BAD_STATE
    assert ros.call(client, InstantiatePrimitive.Request(state=[float('nan')] * 12,
                                                         type=0)).error_code == Response.BAD_STATE

    assert wait_exit(learner, 300) == 0, learner.log()[-3000:]
    stopped_at = time.monotonic()
    first = load_checkpoint(run)['counters']
    assert first['rl_steps'] >= 400
    wait_for(lambda: len(experience) >= first['rl_steps'] and len(sequences) >= first['episodes'], 120,
             "the learner's transitions and sequences")
    # every transition and every episode was published, with consistent fields
    assert len(experience) == first['rl_steps'] and all(t.source == 'rl' for t in experience)
    assert len(sequences) == first['episodes']
    assert sum(len(s.primitives) for s in sequences) == first['rl_steps']
    ends = [t for t in experience if t.terminal or t.truncated]
    assert len(ends) == first['episodes']
    s = sequences[0]
    assert s.origin == 'rl' and s.task == 'reach' and s.fitness == pytest.approx(
        sum(t.reward for t in experience if t.episode_id == s.id), abs=1e-4)
    # each sequence carries the state every primitive started from (object-frame genes are encoded from it)
    states = [list(t.state) for t in experience if t.episode_id == s.id]
    assert len(s.start_states) == len(s.primitives) * 12
    assert np.allclose(np.reshape(s.start_states, (-1, 12)), states)
    assert stats and stats[-1].rl_steps > 0 and stats[-1].sources == ['rl', 'p_s', 'p_d']

    # resume after a pause: counters continue from the checkpoint, the episode log is appended, and its
    # wall clock leaves the pause out (it counts training time: steps to 90 % are timed by it)
    time.sleep(10)
    pause = time.monotonic() - stopped_at
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=600', '-p', 'resume:=true')
    assert wait_exit(learner, 300) == 0, learner.log()[-3000:]
    assert f'resumed at {first["rl_steps"]} steps / {first["episodes"]} episodes' in learner.log()
    second = load_checkpoint(run)['counters']
    assert second['rl_steps'] >= 600 and second['episodes'] > first['episodes']
    with open(run / 'episodes.csv') as f:
        rows = list(csv.DictReader(f))
    assert [int(row['episode']) for row in rows] == list(range(1, second['episodes'] + 1))
    wall = [float(row['wall_s']) for row in rows]
    assert wall == sorted(wall)
    assert wall[first['episodes']] - wall[first['episodes'] - 1] < pause    # one episode's time, not the pause's
    # the resumed learner's transitions all arrive (its writer keeps them for a reader that matches
    # late), none twice, and no episode id was reused
    wait_for(lambda: len(experience) >= second['rl_steps'] and len(sequences) >= second['episodes'], 120,
             "the resumed learner's transitions and sequences")
    assert len(experience) == second['rl_steps'] and len(sequences) == second['episodes']
    assert len({t.episode_id for t in experience}) == second['episodes']


def test_learner_waits_for_a_missing_sim_and_starts_when_it_appears(launch, tmp_path):
    run = tmp_path / 'run'
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=50')
    deadline = time.monotonic() + 60
    while 'waiting for the sim' not in learner.log() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert learner.alive() and 'waiting for the sim' in learner.log()
    start_sim(launch)
    assert wait_exit(learner, 120) == 0, learner.log()[-3000:]
    assert load_checkpoint(run)['counters']['rl_steps'] >= 50


def test_learner_runs_its_episodes_through_the_execute_primitive_action(launch, tmp_path):
    """sim_interface:=action: the path a real arm's driver is built around (goal, feedback, result)."""
    run = tmp_path / 'run'
    start_sim(launch)
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=150', '-p', 'sim_interface:=action')
    assert wait_exit(learner, 300) == 0, learner.log()[-3000:]
    counters = load_checkpoint(run)['counters']
    assert counters['rl_steps'] >= 150 and counters['episodes'] > 0


def test_the_learner_takes_its_value_of_a_success_from_the_task_spec(launch, tmp_path):
    """stack's TaskSpec says a success is absorbing (0.13); an explicit sac.success_reward wins."""
    start_sim(launch, '-p', 'task:=stack', cap=150)
    for name, extra, expected in (('task', (), 0.13), ('set', ('-p', 'sac.success_reward:=0.0'), 0.0)):
        run = tmp_path / name
        learner = start_learner(launch, run, '-p', 'task:=stack', '-p', 'total_rl_steps:=1', *extra)
        assert wait_exit(learner, 120) == 0, learner.log()[-3000:]
        assert json.loads((run / 'learner.json').read_text())['sac']['success_reward'] == pytest.approx(expected)
        assert f'absorbing success {expected:g}' in learner.log()


def test_the_learner_takes_a_dense_task_s_own_sac_defaults(launch, tmp_path):
    """Dense cleanup turns the success lower bound on (erlap_learner.sac.DENSE_TASK_DEFAULTS); a parameter wins."""
    start_sim(launch, '-p', 'task:=cleanup', cap=210)
    for name, extra, expected in (('task', (), True), ('set', ('-p', 'sac.success_lower_bound:=false'), False)):
        run = tmp_path / name
        learner = start_learner(launch, run, '-p', 'task:=cleanup', '-p', 'total_rl_steps:=1', *extra)
        assert wait_exit(learner, 120) == 0, learner.log()[-3000:]
        assert json.loads((run / 'learner.json').read_text())['sac']['success_lower_bound'] is expected
        assert ('success lower bound' in learner.log()) is expected, learner.log()[-3000:]


def test_an_unknown_sim_interface_is_refused_with_a_clear_message(launch, tmp_path):
    learner = start_learner(launch, tmp_path / 'run', '-p', 'sim_interface:=carrier_pigeon')
    assert wait_exit(learner, 60) == 2
    assert "unknown sim interface 'carrier_pigeon'" in learner.log() and 'Traceback' not in learner.log()


def test_a_policy_evaluates_alike_in_the_embedded_core_and_through_a_sim_node(launch, tmp_path):
    """scripts/evaluate --driver: the same episodes through the interfaces a real arm's driver serves."""
    run = tmp_path / 'run'
    start_sim(launch)
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=300')
    assert wait_exit(learner, 300) == 0, learner.log()[-3000:]
    evaluations = {}
    for name, extra in (('embedded', []), ('driver', ['--driver', '/', '--session', 'evaluation'])):
        done = subprocess.run([str(ROOT / 'scripts/evaluate'), str(run / 'checkpoints/learner.pt'), '--episodes', '6',
                               '--out', str(tmp_path / name), *extra], capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-3000:]
        evaluations[name] = json.loads((tmp_path / name / 'evaluation.json').read_text())
        with open(tmp_path / name / 'evaluation.csv') as f:
            evaluations[name]['rows'] = list(csv.DictReader(f))
    embedded, driver = evaluations['embedded'], evaluations['driver']
    assert driver['driver'] == '/' and embedded['driver'] == 'embedded' and driver['episodes'] == 6
    for a, b in zip(embedded['rows'], driver['rows']):
        assert (a['seed'], a['success'], a['primitives'], a['ended']) == \
            (b['seed'], b['success'], b['primitives'], b['ended'])
        assert float(a['ret']) == pytest.approx(float(b['ret']), abs=1e-4)
    failed = [row for row in embedded['rows'] if row['success'] == 'False']
    assert embedded['failed']['episodes'] == len(failed) == sum(embedded['failed']['ended'].values())
