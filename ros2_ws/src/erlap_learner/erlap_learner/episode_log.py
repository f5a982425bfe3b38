"""episodes.csv, one row per RL episode of a run: written by the learner node, read by the run's scripts.

rl_steps: the learner's RL primitives by the episode's end; evolver_steps: the evolver's transitions D
holds by then (env steps of either source); wall_s: seconds of training by then, a pause between a stop
and its resume left out. Runs before the step counters were named apart called the
rl_steps column env_steps, and had no evolver_steps.
"""

from __future__ import annotations

import csv
from pathlib import Path

COLUMNS = ('episode', 'rl_steps', 'evolver_steps', 'low_level_steps', 'return', 'success', 'primitives', 'wall_s')


def read_episode_log(path: Path) -> list[dict]:
    """The rows of an episodes.csv as dicts of strings, older files' columns under today's names; [] if absent."""
    try:
        with open(path, newline='') as f:
            rows = list(csv.DictReader(f))
    except FileNotFoundError:
        return []
    for row in rows:
        row.setdefault('rl_steps', row.get('env_steps'))
    return rows
