"""System test: sim, learner and evolver as processes; evolved transitions reach the learner's buffer D."""

from __future__ import annotations

import csv
import json
import re
import time

import graph
import torch
from erlap_nodes import start, start_evolver, start_learner, start_sim, wait_exit


def test_evolver_executes_rl_and_evolved_sequences_into_the_learners_buffer(launch, ros, tmp_path):
    from erlap_core.topics import EXPERIENCE_QOS
    from erlap_msgs.msg import PopulationSummary, Transition

    experience, summaries = [], []
    ros.node.create_subscription(Transition, '/erlap/experience', experience.append, EXPERIENCE_QOS)
    ros.node.create_subscription(PopulationSummary, '/erlap/population', summaries.append, 10)
    run = tmp_path / 'run'
    start_sim(launch)
    evolver = start_evolver(launch, run / 'populations.json', '-p', 'evolve_every:=3', '-p', 'summary_period:=1.0',
                            '-p', 'save_every:=5')
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=1200')
    assert wait_exit(learner, 400) == 0, learner.log()[-3000:]
    time.sleep(2.0)
    assert evolver.alive(), evolver.log()[-3000:]

    # the learner's replay buffer holds transitions of all three sources
    buffer = torch.load(run / 'checkpoints/learner.pt', weights_only=True)['buffer']
    by_source = torch.bincount(buffer['source'].long(), minlength=3).tolist()
    assert all(n > 0 for n in by_source), by_source
    assert buffer['size'] == sum(by_source)
    # the evolver kept its share of env steps, the learner waiting for it where it fell behind
    from erlap_learner.learner import EVOLVER_LAG
    assert by_source[1] + by_source[2] >= 1200 - EVOLVER_LAG - 200, by_source
    # episodes.csv counts the evolver's env steps beside the learner's, as they entered D
    with open(run / 'episodes.csv') as f:
        counted = [int(r['evolver_steps']) for r in csv.DictReader(f)]
    assert counted == sorted(counted) and 0 < counted[-1] <= by_source[1] + by_source[2]

    # the evolver published them with their tags, whole episodes each closed by its last transition
    evolved = [t for t in experience if t.source in ('p_s', 'p_d')]
    assert {t.source for t in evolved} == {'p_s', 'p_d'}
    episodes = {}
    for t in evolved:
        episodes.setdefault(t.episode_id, []).append(t)
    closed = [e for e in episodes.values() if e[-1].terminal or e[-1].truncated]
    assert len(closed) >= len(episodes) - 1      # the one in flight at shutdown may be open
    assert all([t.step for t in e] == list(range(len(e))) for e in closed)

    # evolution happened: offspring of several operators, some re-instantiated by the learner
    last = summaries[-1]
    assert last.success_size > 0 and last.development_size > 0 and last.executions > 0
    assert last.instantiations > 0
    assert 1 <= last.success_lineages <= last.success_size and 1 <= last.development_lineages <= last.development_size
    assert any(o.startswith('mutation_') for o in last.development_origins + last.success_origins)

    # the populations survive a restart of the evolver
    assert evolver.stop() == 0
    saved = json.loads((run / 'populations.json').read_text())
    assert len(saved['success']) == last.success_size
    evolver = start_evolver(launch, run / 'populations.json')
    deadline = time.monotonic() + 120                # a wide bound on a node's start
    while 'reloaded populations' not in evolver.log() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert f'|P_s| {len(saved["success"])}' in evolver.log(), evolver.log()[-2000:]


def test_the_learner_waits_for_an_evolver_slower_than_itself_so_each_runs_half_of_the_env_steps(launch, tmp_path):
    from erlap_learner.learner import EVOLVER_LAG
    run = tmp_path / 'run'
    start_sim(launch)                                 # the learner's, unpaced
    # the evolver's at 5x real time: a reach (20 control steps of 0.05 s) takes 0.2 s, several times the learner's
    start(launch, graph.sim(namespace='/slow', task='reach', max_execution_length=60, realtime_factor=5.0), ())
    start_evolver(launch, run / 'populations.json', '-p', 'sim_namespace:=/slow', '-p', 'evolve_every:=3')
    learner = start_learner(launch, run, '-p', 'total_rl_steps:=400')
    assert wait_exit(learner, 600) == 0, learner.log()[-3000:]
    buffer = torch.load(run / 'checkpoints/learner.pt', weights_only=True)['buffer']
    rl, p_s, p_d = torch.bincount(buffer['source'].long(), minlength=3).tolist()
    # unpaced, the learner would have run its 400 primitives while the evolver ran a fraction of as many
    assert 400 <= rl <= 403 and p_s + p_d >= 400 - EVOLVER_LAG - 60, (rl, p_s, p_d)      # episodes: <= 3 reaches
    waited = re.search(r'\((\d+) s waiting for the evolver\)', learner.log())
    assert waited and int(waited.group(1)) > 0, learner.log()[-2000:]


def test_an_unknown_placement_is_refused_with_a_clear_message(launch, tmp_path):
    evolver = start_evolver(launch, tmp_path / 'populations.json', '-p', 'placement:=somewhere')
    assert wait_exit(evolver, 60) == 2
    assert "placement must be one of ['fresh', 'own'], not 'somewhere'" in evolver.log()
    assert 'Traceback' not in evolver.log()


def test_the_evolver_defaults_its_rank_and_kept_successes_by_reward_mode_and_task(launch, tmp_path):
    """Through evolver.yaml, as `ros2 run` gets it: a sparse reward's defaults, a task's, and a -p over them."""
    from erlap_nodes import wait_for
    cases = {(): 'dense reward: P_s ranked by fitness, successes of re-instantiated primitives not kept',
             ('-p', 'reward_mode:=sparse'):
                 'sparse reward: P_s ranked by progress, successes of re-instantiated primitives kept',
             ('-p', 'reward_mode:=sparse', '-p', 'rank:=novelty', '-p', 'keep_instantiated_successes:=false'):
                 'sparse reward: P_s ranked by novelty, successes of re-instantiated primitives not kept',
             ('-p', 'task:=nut_assembly'):         # a task's own default (DENSE_TASK_DEFAULTS)
                 'dense reward: P_s ranked by success_first, successes of re-instantiated primitives not kept'}
    for k, (extra, line) in enumerate(cases.items()):
        evolver = start_evolver(launch, tmp_path / f'populations{k}.json', *extra)
        # it says its ranking as it starts, then waits for a sim (none here), where a SIGINT stops it cleanly
        wait_for(lambda: 'waiting for the sim' in evolver.log(), 120, 'the evolver to start')  # noqa: B023
        assert line in evolver.log(), evolver.log()[-2000:]
        assert evolver.stop() == 0
        # and writes them down, for a resume to continue with (scripts/train pins them)
        written = json.loads((tmp_path / 'evolver.json').read_text())['parameters']
        assert f'ranked by {written["rank"]}' in line and ('not kept' in line) != written['keep_instantiated_successes']
