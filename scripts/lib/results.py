"""What a run directory says: its episodes, when training success reached a level, its learning curve, and
how the bag and the final replay buffer D account for each other."""

from __future__ import annotations

import fcntl
import json
import os
import subprocess
import time
from pathlib import Path

import yaml
from erlap_learner.episode_log import read_episode_log

GRID = Path(__file__).resolve().parents[2] / 'results' / 'grid.yaml'   # the paper's tables, as grids of runs

# what scripts/reproduce itself writes into the clone while its runs go: not a change of the code they run
RENDERED = (':!docs', ':!README.md', ':!results')


def git_commit(root: Path) -> str:
    """The checked-out commit, '+changes' when tracked files of the code differ from it (the documents and
    records the grid renders do not count); 'unknown' outside a clone."""
    def git(*args):
        return subprocess.run(['git', '-C', str(root), *args], capture_output=True, text=True).stdout.strip()
    try:
        head = git('rev-parse', '--short', 'HEAD')
        changed = git('status', '--porcelain', '--untracked-files=no', '--', '.', *RENDERED)
        return (head + ('+changes' if changed else '')) or 'unknown'
    except OSError:
        return 'unknown'


def load_grid(path: Path = GRID) -> dict:
    return yaml.safe_load(path.read_text())


def seed_count(spec: dict, task: str, variant: str) -> int:
    """How many seeds a variant runs on a task: the variant's, unless grid.yaml asks more of that task."""
    return spec.get('seeds_by_task', {}).get(task, {}).get(variant, spec['variants'][variant])


def cell_label(table: str, task: str, variant: str, seed: int) -> str:
    """How the grid names a cell when it speaks of it: 'table2 lift MAPLE seed 0'."""
    return f'{table} {task} {variant} seed {seed}'


def read_json(path: Path) -> dict:
    """A JSON file's object; {} where it is absent or torn (a run killed while writing it)."""
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return {}


def read_records(root: Path, table: str = 'table*') -> list[dict]:
    """The committed records of a grid table (or of every table), in path order; the superseded ones below
    each task's ``superseded/`` are not among them."""
    return [json.loads(p.read_text()) for p in sorted((root / 'results').glob(f'{table}/*/*.json'))]


RUN_LOCK = 'running.lock'     # in a run directory: held by the scripts/train that runs it


class RunInUse(RuntimeError):
    """Another process runs this run directory: a second writer would corrupt it, a clean-up delete it."""

    def __init__(self, run: Path, holder: str):
        super().__init__(f'{run} is being run by process {holder}; wait for it to end, or stop it')


def hold_run(run: Path):
    """Take ``run`` for this process (scripts/train) while the returned file stays open. The lock is the
    kernel's (flock), so it ends with the process however that ends, kill -9 included: no stale lock."""
    run.mkdir(parents=True, exist_ok=True)
    lock = open(run / RUN_LOCK, 'a+')
    for _ in range(10):          # a run_holder probe holds the lock for an instant: try again
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            break
        except BlockingIOError:
            time.sleep(0.05)
    else:
        lock.seek(0)
        holder = lock.read().strip() or '?'
        lock.close()
        raise RunInUse(run, holder)
    lock.truncate(0)
    lock.write(f'{os.getpid()}\n')
    lock.flush()
    return lock


def run_holder(run: Path) -> str | None:
    """The process id of the scripts/train that runs ``run`` now, or None where none does."""
    try:
        with open(run / RUN_LOCK) as lock:
            try:
                fcntl.flock(lock, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:
                return lock.read().strip() or '?'
    except FileNotFoundError:
        pass
    return None


def resumes(run: Path) -> bool:
    """A run stopped with a checkpoint: started again, it continues from there rather than anew."""
    return (run / 'checkpoints' / 'learner.pt').is_file()


def read_episodes(run: Path) -> list[dict]:
    return read_episode_log(run / 'episodes.csv')


def total_env_steps(row: dict) -> int:
    """An episodes.csv row's total env steps so far: the learner's and the evolver's transitions in D."""
    return int(row['rl_steps']) + int(row.get('evolver_steps') or 0)


def time_to_success(rows: list[dict], levels=(0.9, 0.95), window: int = 100) -> dict:
    """First point where the learner's last `window` RL episodes reached each success level.

    These are the stochastic training episodes, so the figure is conservative: the deterministic
    policy that the evaluation runs usually does better at the same point.
    """
    success = [float(r['success']) for r in rows]
    reached = {}
    for level in levels:
        for k in range(window, len(rows) + 1):
            if sum(success[k - window:k]) >= level * window - 1e-9:
                row = rows[k - 1]
                reached[f'{level:g}'] = {'episode': k, 'rl_steps': int(row['rl_steps']),
                                         'minutes': round(float(row['wall_s']) / 60, 2)}
                if row.get('evolver_steps'):      # counted: the learner's and the evolver's env steps
                    reached[f'{level:g}']['total_env_steps'] = int(row['rl_steps']) + int(row['evolver_steps'])
                break
        else:
            reached[f'{level:g}'] = None
    return reached


def plot_learning_curve(run: Path) -> Path | None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    rows = read_episodes(run)
    if not rows:
        return None
    steps = np.array([int(r['rl_steps']) for r in rows])
    success = np.array([float(r['success']) for r in rows])
    ret = np.array([float(r['return']) for r in rows])
    window = max(1, min(50, len(rows) // 5))
    kernel = np.ones(window) / window
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a.plot(steps[window - 1:], np.convolve(success, kernel, 'valid'), color='tab:green')
    a.set_ylabel(f'success rate\n(last {window} episodes)')
    a.set_ylim(-0.02, 1.02)
    b.plot(steps, ret, '.', ms=2, alpha=0.3, color='tab:blue')
    b.plot(steps[window - 1:], np.convolve(ret, kernel, 'valid'), color='tab:blue')
    b.set_ylabel('episode return')
    b.set_xlabel('RL environment steps (primitives)')
    a.set_title(f'{run.name}: RL episodes of the learner')
    fig.tight_layout()
    out = run / 'learning_curve.png'
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def recorded_but_not_in_buffer(run: Path) -> dict | None:
    """Per source, transitions the bag holds that never entered the final D (``added`` counts every transition
    D took in, overwritten or not). RL ones are steps a crashed learner ran after its last checkpoint and ran
    again; the evolver's arrived while the learner was down or since its last checkpoint. None when the run
    has no audit or its checkpoint no buffer."""
    audit = run / 'bag' / 'audit' / 'summary.json'
    checkpoint = run / 'checkpoints' / 'learner.pt'
    if not audit.is_file() or not checkpoint.is_file():
        return None
    import torch
    from erlap_core.experience import SOURCES
    state = torch.load(checkpoint, weights_only=True)
    if 'buffer' not in state:
        return None
    added = dict(zip(SOURCES, state['buffer']['added'].tolist()))
    recorded = json.loads(audit.read_text())['by_source']
    return {s: recorded.get(s, 0) - added[s] for s in SOURCES}
