"""A finished grid cell's small committed record: its evaluation, downsampled curves, env steps counted in the
bag by source, steps to 90 %, wall time, commit and CPU (and those it started on, if it resumed on others)."""

from __future__ import annotations

import csv
from pathlib import Path

import evolver_settings
import learner_settings
import numpy as np
from compare import VARIANTS
from erlap_core.files import write_json
from render_table import cap_of

from results import read_episodes, read_json, time_to_success, total_env_steps

CURVE_POINTS = 100         # a record's curves are downsampled to about this many points


def downsample(rows: list, points: int = CURVE_POINTS) -> list:
    if len(rows) <= points:
        return rows
    keep = np.unique(np.linspace(0, len(rows) - 1, points).round().astype(int))
    return [rows[k] for k in keep]


def curve(run: Path, window: int = 100) -> list[list[float]]:
    """[total env steps, training success, training return] of the last ``window`` RL episodes, over the run.
    Total env steps are counted (the learner's plus the evolver's transitions in D at each episode's end)."""
    rows = read_episodes(run)
    success = np.array([float(r['success']) for r in rows])
    ret = np.array([float(r['return']) for r in rows])
    points = []
    for k, r in enumerate(rows):
        lo = max(0, k + 1 - window)
        total = total_env_steps(r)
        points.append([total, round(float(success[lo:k + 1].mean()), 4), round(float(ret[lo:k + 1].mean()), 4)])
    return downsample(points)


def proportion(run: Path) -> list[list[float]]:
    """[transitions recorded, Eq. 8 proportion] from the bag's audit: what the recorder saw."""
    path = run / 'bag' / 'audit' / 'proportion.csv'
    if not path.is_file():
        return []
    with open(path) as f:
        rows = [[int(r['transitions']), round(float(r['proportion']), 5)] for r in csv.DictReader(f)]
    return downsample(rows)


def build_record(run: Path, table: str, spec: dict, task: str, variant: str, seed: int) -> dict:
    summary, config = read_json(run / 'summary.json'), read_json(run / 'config.json')
    audit = read_json(run / 'bag' / 'audit' / 'summary.json')
    evaluation = read_json(run / 'evaluation.json')
    reached = time_to_success(read_episodes(run)).get('0.9')
    by_source = audit.get('by_source', {})
    return {
        'table': table, 'task': task, 'reward_mode': spec['reward_mode'], 'variant': variant, 'seed': seed,
        'budget_env_steps': spec['tasks'][task][1], 'max_execution_length': cap_of(config),
        'evaluation': {k: evaluation.get(k) for k in ('episodes', 'success_rate', 'return_mean', 'return_std',
                                                     'primitives_mean', 'failed') if k in evaluation},
        'env_steps': {**by_source, 'total': sum(by_source.values())},       # counted in the bag
        'offspring_by_operator': audit.get('offspring_by_operator', {}),   # offspring, and those that reached the goal
        # per source, episodes by how they ended: goal, lost (an object off the table), truncated
        **({'episodes_ended': audit['episodes_ended']} if 'episodes_ended' in audit else {}),
        'to_90': reached and {'total_env_steps': reached.get('total_env_steps'), 'rl_steps': reached['rl_steps'],
                              'minutes': reached['minutes']},
        'wall_minutes': summary.get('wall_minutes'),
        'restarts': sum((summary.get('restarts') or {}).values()),
        'curve': curve(run), 'proportion': proportion(run),
        'commit': config.get('commit', 'unknown'), 'cpu': summary.get('cpu') or config.get('cpu'),
        # a run stopped and resumed on other code or another CPU: what its first part ran on
        **({'started': started} if (started := config.get('started')) and any(
            started[k] != config.get(k) for k in started) else {}),
        'update_precision': summary.get('update_precision'),
        'train_options': VARIANTS[variant][0],
        # gene frame, rank and kept successes as the evolver resolved them (absent: evolution off)
        **({'evolver': evolver} if (evolver := evolver_settings.of_run(run)) else {}),
        'learner': learner_settings.of_run(run),       # the success lower bound as the learner resolved it
        'learner_params': spec.get('learner_params', {}).get(task, []),
        'success_reward': read_json(run / 'learner.json').get('sac', {}).get('success_reward'),
        # total env steps when the first successful episode ended, and its source (audits before it: absent)
        **({'first_success': audit['first_success']} if 'first_success' in audit else {}),
    }


def write_record(path: Path, record: dict) -> None:
    write_json(path, record, indent=1)
