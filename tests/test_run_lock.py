"""One process per run directory: scripts/train holds its run, and the grid and scripts/compare keep off a run
that another process holds, rather than deleting, moving or writing into it."""

import os
import subprocess
import sys
from pathlib import Path

import compare
import grid
import pytest

from results import RunInUse, hold_run, run_holder

ROOT = Path(__file__).resolve().parents[1]
HOLDER = ('import sys, time\n'
          f'sys.path.insert(0, {str(ROOT / "scripts" / "lib")!r})\n'
          'from pathlib import Path\n'
          'from results import hold_run\n'
          'lock = hold_run(Path(sys.argv[1]))\n'
          "print('held', flush=True)\n"
          'time.sleep(120)\n')


@pytest.fixture
def held():
    """``hold(run)`` holds a run directory from another process, as a running scripts/train does, and returns
    that process; every one is killed after the test."""
    def hold(run: Path) -> subprocess.Popen:
        proc = subprocess.Popen([sys.executable, '-c', HOLDER, str(run)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == 'held'
        started.append(proc)
        return proc

    started: list[subprocess.Popen] = []
    yield hold
    for proc in started:
        proc.kill()
        proc.wait()


def test_a_held_run_is_refused_to_a_second_process_and_freed_when_its_holder_is_killed(tmp_path, held):
    run = tmp_path / 'run'
    holder = held(run)
    (run / 'episodes.csv').write_text('episode,rl_steps\n1,5\n')     # killed before a checkpoint, it seems
    assert run_holder(run) == str(holder.pid)
    with pytest.raises(RunInUse, match=f'process {holder.pid}'):
        hold_run(run)
    with pytest.raises(RunInUse):
        compare.prepare(run, None)          # it would remove a run without a checkpoint as a killed one
    assert (run / 'episodes.csv').is_file()
    holder.kill()
    holder.wait()                           # kill -9: the kernel drops the lock with the process
    assert run_holder(run) is None
    with hold_run(run) as lock:
        lock.seek(0)
        assert lock.read().strip() == str(os.getpid()) and run_holder(tmp_path / 'never-ran') is None
    assert compare.prepare(run, None) is False and not run.exists()


def test_the_grid_leaves_a_cell_that_another_process_runs_to_it(grid_root, held, monkeypatch, capsys):
    busy, free = ('table1', 'lift', 'ERLAP', 0), ('table1', 'lift', 'ERLAP', 1)
    held(grid.run_path(*busy))
    assert grid.main(['table1', '--tasks', 'lift', '--variants', 'ERLAP', '--seeds', '0,1', '--dry-run']) == 0
    out = capsys.readouterr().out
    assert 'table1 lift ERLAP seed 0: running in process' in out and '0 of 1 cells done; 1 to run' in out
    assert 'lift ERLAP seed 1:' in out and 'lift ERLAP seed 0:' not in out.split('to run')[1]
    # planned while free, started elsewhere before its turn came: skipped, its slot goes to the next cell
    held(grid.run_path(*free))
    ran = []
    monkeypatch.setattr(grid, 'train_command', lambda run, *a, **k: ran.append(run) or [sys.executable, '-c', ''])
    tables = grid.load_grid(grid_root / 'results' / 'grid.yaml')
    grid.run_grid(tables, [free, ('table1', 'lift', 'ERLAP', 2)], jobs=1, base_domain=90)
    assert 'table1 lift ERLAP seed 1: skipped' in capsys.readouterr().out
    assert ran == [grid.run_path('table1', 'lift', 'ERLAP', 2)]


def test_scripts_train_refuses_a_run_directory_that_another_process_runs(tmp_path, held):
    run = tmp_path / 'run'
    holder = held(run)
    train = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'lib' / 'train.py'), '--task', 'reach',
                            '--rl-steps', '10', '--run-dir', str(run), '--resume'],
                           capture_output=True, text=True, timeout=300)
    assert train.returncode == 2 and f'is being run by process {holder.pid}' in train.stderr
    assert not (run / 'config.json').exists() and not (run / 'logs').exists()
