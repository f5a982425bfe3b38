"""System-test fixtures: real node processes on an isolated ROS domain, and an in-test rclpy client node."""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts' / 'lib'))   # rostools
sys.path.insert(0, str(ROOT / 'tests'))             # erlap_nodes

# Isolate every test run: its own domain, discovery on this machine only. Set before rclpy initializes.
# Under pytest-xdist every worker (gw0, gw1, ...) gets a domain of its own, DOMAINS_PER_WORKER apart, from
# a base shared by the run: a test may use the next domains too (scripts/compare --jobs 2 does).
DOMAINS_PER_WORKER = 3
worker = os.environ.get('PYTEST_XDIST_WORKER')
if worker:
    run = os.environ['PYTEST_XDIST_TESTRUNUID']
    base = int(os.environ.get('ROS_DOMAIN_ID') or random.Random(run).randint(10, 80))
    os.environ['ROS_DOMAIN_ID'] = str(base + DOMAINS_PER_WORKER * int(worker.removeprefix('gw')))
else:
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.Random(os.getpid()).randint(10, 99)))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


class NodeProcess:
    """A node started through scripts/run_node, with its output in a log file."""

    def __init__(self, package: str, executable: str, args: list[str], log_path: Path):
        self.name = f'{package}/{executable}'
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.proc = subprocess.Popen([str(ROOT / 'scripts' / 'run_node'), package, executable, *args],
                                     stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def log(self) -> str:
        self._log.flush()
        return self.log_path.read_text(errors='replace')

    def stop(self, sig=signal.SIGINT, timeout: float = 10.0) -> int:
        if self.alive():
            os.killpg(self.proc.pid, sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        self._log.close()
        return self.proc.returncode


@pytest.fixture
def launch(tmp_path):
    """launch(package, executable, *args) starts a node process; all are stopped at teardown."""
    started: list[NodeProcess] = []

    def start(package: str, executable: str, *args: str) -> NodeProcess:
        node = NodeProcess(package, executable, list(args), tmp_path / f'{executable}-{len(started)}.log')
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()


@pytest.fixture
def ros():
    """An rclpy client node spinning in a background executor (see rostools.RosClient)."""
    from rostools import RosClient
    client = RosClient()
    yield client
    client.close()


@pytest.fixture
def grid_root(tmp_path, monkeypatch):
    """A clone in miniature for scripts/reproduce to work in: results/grid.yaml (the real one) and docs/."""
    import grid
    import render_table
    (tmp_path / 'results').mkdir()
    shutil.copy(ROOT / 'results' / 'grid.yaml', tmp_path / 'results' / 'grid.yaml')
    (tmp_path / 'docs').mkdir()
    for module in (grid, render_table):
        monkeypatch.setattr(module, 'ROOT', tmp_path)
    return tmp_path
