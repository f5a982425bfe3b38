"""scripts/train --resume continues a run with the options it started with, whatever today's defaults."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from erlap_core.experience import TASK_CAP
from erlap_nodes import ROOT


def started(tmp_path, *options: str, name: str = 'run') -> tuple:
    """A run directory with the config.json that scripts/train writes as a run starts."""
    from train import parse_args
    run = tmp_path / name
    run.mkdir()
    args = parse_args([*options, '--run-dir', str(run)])
    (run / 'config.json').write_text(json.dumps({**vars(args), 'commit': 'abc1234'}))
    return run, args


def resumed(run, *options: str):
    from train import parse_args, resume_as_started
    argv = [*options, '--run-dir', str(run), '--resume']
    args = parse_args(argv)
    resume_as_started(args, argv)
    return args


def node_params(args, run, package: str = 'erlap_evolver') -> dict:
    from train import run_graph
    return next(n.params for n in run_graph(args, run) if n.package == package)


def test_a_bare_resume_continues_the_run_as_it_started(tmp_path):
    run, first = started(tmp_path, '--task', 'stack', '--reward-mode', 'sparse', '--seed', '2', '--no-evolver',
                         '--replay-mode', 'per', '--rl-steps', '300', '--hold-temperatures')
    args = resumed(run)
    for option in ('task', 'reward_mode', 'seed', 'no_evolver', 'replay_mode', 'rl_steps', 'max_length',
                   'hold_temperatures'):
        assert getattr(args, option) == getattr(first, option), option
    assert args.rl_steps == 300 and args.max_length == first.max_length > 0
    # what only this part needs is as given: a larger budget continues a finished run
    assert resumed(run, '--rl-steps', '600', '--minutes', '5').rl_steps == 600


def test_the_evolver_s_resolved_rank_is_pinned_so_a_changed_default_does_not_change_the_run(tmp_path):
    run, first = started(tmp_path, '--task', 'reach', '--reward-mode', 'sparse')
    assert first.rank is None and first.keep_instantiated_successes is None     # left to the evolver node
    # what the evolver node wrote as it started, under defaults that have since changed
    (run / 'evolver.json').write_text(json.dumps({'reward_mode': 'sparse', 'parameters': {
        'rank': 'fitness', 'keep_instantiated_successes': False, 'gene_frame': 'object', 'success_size': 200}}))
    args = resumed(run)
    assert node_params(args, run).items() >= {'rank': 'fitness', 'keep_instantiated_successes': False,
                                                 'gene_frame': 'object'}.items()


def test_the_learner_s_resolved_success_lower_bound_is_pinned(tmp_path):
    run, first = started(tmp_path, '--task', 'cleanup')
    assert first.success_lower_bound is None                   # left to the learner node: the task's default
    assert 'sac.success_lower_bound' not in node_params(first, run, 'erlap_learner')
    # what the learner node wrote as it started, under a task default that has since changed
    (run / 'learner.json').write_text(json.dumps({'sac': {'success_lower_bound': False, 'gamma': 0.9}}))
    assert node_params(resumed(run), run, 'erlap_learner')['sac.success_lower_bound'] is False
    # a learner.json from before the setting existed: the run had no bound
    (run / 'learner.json').write_text(json.dumps({'sac': {'gamma': 0.9}}))
    assert node_params(resumed(run), run, 'erlap_learner')['sac.success_lower_bound'] is False
    # a run from before the option could be negated recorded False when it was not given, and stays off
    run, _ = started(tmp_path, '--task', 'cleanup', '--no-success-lower-bound', name='old')
    assert node_params(resumed(run), run, 'erlap_learner')['sac.success_lower_bound'] is False


def test_a_run_without_evolver_json_says_its_evolver_takes_today_s_defaults(tmp_path, capsys):
    run, _ = started(tmp_path, '--task', 'reach', '--reward-mode', 'sparse', '--rank', 'novelty')
    args = resumed(run)
    out = capsys.readouterr().out
    assert 'gene frame, keep instantiated successes' in out and 'started before evolver.json' in out
    assert args.rank == 'novelty' and node_params(args, run)['rank'] == 'novelty'
    resumed(started(tmp_path, '--task', 'reach', '--no-evolver', name='maple')[0])
    assert 'evolver' not in capsys.readouterr().out           # evolution off: nothing to say


def test_an_option_that_differs_from_the_run_s_is_refused_naming_both(tmp_path):
    from resume import ResumeRefused
    run, _ = started(tmp_path, '--task', 'lift', '--seed', '1', '--rank', 'progress')
    resumed(run, '--task', 'lift', '--seed', '1')                 # the same again: fine
    assert resumed(run, '--max-length', str(TASK_CAP)).max_length > TASK_CAP     # as scripts/compare passes it
    with pytest.raises(ResumeRefused) as refused:
        resumed(run, '--seed', '2', '--rank', 'fitness', '--no-evolver')
    message = str(refused.value)
    assert '--seed 2 (it started with --seed 1)' in message
    assert '--rank fitness (it started with --rank progress)' in message
    assert '--no-evolver (it started without --no-evolver)' in message


def test_scripts_train_refuses_such_a_resume_and_leaves_the_run_as_it_was(tmp_path):
    run, _ = started(tmp_path, '--task', 'reach', '--seed', '1')
    before = (run / 'config.json').read_text()
    train = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'lib' / 'train.py'), '--seed', '3',
                            '--run-dir', str(run), '--resume'], capture_output=True, text=True, timeout=300)
    assert train.returncode == 2, train.stdout + train.stderr
    assert '--seed 3 (it started with --seed 1)' in train.stderr
    assert (run / 'config.json').read_text() == before and not (run / 'logs').exists()
    empty = tmp_path / 'empty'
    empty.mkdir()
    train = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'lib' / 'train.py'), '--run-dir', str(empty),
                            '--resume'], capture_output=True, text=True, timeout=300)
    assert train.returncode == 2 and 'no config.json: there is no run there to resume' in train.stderr
