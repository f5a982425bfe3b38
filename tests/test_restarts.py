"""The main job survives a crash of any node: scripts/train restarts what died, and the run finishes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import torch
from erlap_nodes import ROOT, wait_for
from rosbags.highlevel import AnyReader
from test_main_job import episodes_logged, node_processes_of, small_learner


def pids(run) -> dict:
    try:
        return json.loads((run / 'logs' / 'pids.json').read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return {}


def kill(run, name: str) -> int:
    pid = pids(run)[name]
    os.kill(pid, signal.SIGKILL)
    wait_for(lambda: pids(run).get(name, pid) != pid, 120, f'{name} restarted')
    return pid


def bag_transitions(bag) -> set:
    from erlap_recorder.bag import segments
    keys = set()
    with AnyReader(segments(bag)) as reader:
        connections = [c for c in reader.connections if c.topic == '/erlap/experience']
        for c, _, raw in reader.messages(connections=connections):
            m = reader.deserialize(raw, c.msgtype)
            params = np.zeros(4, np.float32)        # padded as D stores them (reach's library: 4 at most)
            params[:len(m.primitive.params)] = m.primitive.params
            keys.add((np.asarray(m.state, np.float32).tobytes(), params.tobytes()))
    return keys


def test_train_restarts_each_killed_node_and_finishes(tmp_path):
    run = tmp_path / 'run'
    with open(tmp_path / 'train.log', 'w') as log:
        train = subprocess.Popen([sys.executable, str(ROOT / 'scripts/lib/train.py'), '--task', 'reach',
                                  '--rl-steps', '2500', '--eval-episodes', '5', '--run-dir', str(run),
                                  '--learner-params', small_learner(tmp_path)], stdout=log, stderr=subprocess.STDOUT)
        try:
            # each node once, at a different moment: evolver, recorder, the learner's sim, then the learner
            for name, episodes in (('evolver', 20), ('recorder', 50), ('sim1', 80), ('learner', 120)):
                wait_for(lambda n=episodes: episodes_logged(run) >= n, 300, f'{episodes} RL episodes')
                if name == 'learner':
                    wait_for(lambda: (run / 'checkpoints/learner.pt').is_file(), 60, 'a checkpoint')
                if name == 'evolver':       # killed after its first save, so that there is something to reload
                    wait_for(lambda: (run / 'populations.json').is_file(), 120, 'saved populations')
                kill(run, name)
            assert train.wait(600) == 0, (tmp_path / 'train.log').read_text()[-3000:]
        finally:
            if train.poll() is None:
                train.kill()
    output = (tmp_path / 'train.log').read_text()
    summary = json.loads((run / 'summary.json').read_text())
    assert summary['ended'] == 'finished' and not summary['interrupted'], output[-2000:]
    assert summary['restarts'] == {'learner': 1, 'evolver': 1, 'sim1': 1, 'sim2': 0, 'recorder': 1}
    assert [e['exit_code'] for e in summary['restart_events']] == [-signal.SIGKILL] * 4
    assert 'restarts: learner 1, evolver 1, sim1 1, recorder 1' in output
    assert (run / 'evaluation.json').is_file()

    state = torch.load(run / 'checkpoints/learner.pt', weights_only=True)
    assert state['counters']['rl_steps'] >= 2500
    # the evolver reloaded its populations and went on evolving and executing
    evolver_log = (run / 'logs/evolver.log').read_text()
    assert 'reloaded populations' in evolver_log
    added = dict(zip(('rl', 'p_s', 'p_d'), state['buffer']['added'].tolist()))
    assert added['p_s'] + added['p_d'] > 0
    # the recorder continued the bag in a new segment; no transition of the final D is missing from it
    assert (run / 'bag' / 'bag_1' / 'metadata.yaml').is_file()
    buffer, n = state['buffer'], int(state['buffer']['size'])
    recorded = bag_transitions(run / 'bag')
    in_d = {(buffer['obs'][i].numpy().tobytes(), buffer['params'][i].numpy().tobytes()) for i in range(n)}
    assert in_d <= recorded
    dropped = summary['recorded_but_not_in_D']
    # the learner's restart redid what it ran after its last checkpoint: recorded, not in D
    audit = json.loads((run / 'bag/audit/summary.json').read_text())
    assert dropped['rl'] >= 0 and sum(dropped.values()) == audit['transitions'] - n
    time.sleep(1.0)
    assert not node_processes_of(run), 'nodes outlived scripts/train'


def test_a_node_that_fails_at_start_up_is_not_restarted_in_a_loop(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    sim_interface: carrier_pigeon\n')
    done = subprocess.run([sys.executable, str(ROOT / 'scripts/lib/train.py'), '--task', 'reach', '--rl-steps', '100',
                           '--max-restarts', '2', '--run-dir', str(tmp_path / 'run'), '--learner-params', str(bad)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert 'learner exited (code 2) after 2 restarts' in done.stderr
    assert "unknown sim interface 'carrier_pigeon'" in (tmp_path / 'run/logs/learner.log').read_text()
    assert done.stdout.count('learner exited (code 2)') == 2       # two restarts, then it stopped
