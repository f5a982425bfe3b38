"""Helpers of the system tests that start the sim, learner and evolver nodes on the tiny reach task."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]

LEARNER_YAML = str(ROOT / 'ros2_ws/src/erlap_learner/config/learner.yaml')
EVOLVER_YAML = str(ROOT / 'ros2_ws/src/erlap_evolver/config/evolver.yaml')
SMALL = ['-p', 'sac.hidden:=[128,128]', '-p', 'sac.batch_size:=128', '-p', 'warmup_steps:=200',
         '-p', 'learning_starts:=200']


def start_sim(launch, *extra, cap=60):
    """The sim on the tiny reach task; episodes of at most cap / 20 reaches."""
    return launch('erlap_sim', 'sim_node', '--ros-args', '-p', 'task:=reach', '-p', f'max_execution_length:={cap}',
                  *extra)


def start_learner(launch, run_dir, *extra):
    return launch('erlap_learner', 'learner_node', '--ros-args', '--params-file', LEARNER_YAML,
                  '-p', 'task:=reach', '-p', f'run_dir:={run_dir}', '-p', 'progress_period:=2.0', *SMALL, *extra)


def start_evolver(launch, state_path, *extra):
    return launch('erlap_evolver', 'evolver_node', '--ros-args', '--params-file', EVOLVER_YAML,
                  '-p', 'task:=reach', '-p', f'state_path:={state_path}', *extra)


def wait_for(predicate, timeout=30.0, what='condition'):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f'timed out waiting for {what}')
        time.sleep(0.05)


def wait_exit(node, timeout):
    try:
        return node.proc.wait(timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f'{node.name} still running after {timeout} s:\n{node.log()[-3000:]}')


def load_checkpoint(run_dir):
    return torch.load(run_dir / 'checkpoints' / 'learner.pt', weights_only=True)
