"""What an evaluation's misses are made of, from ``scripts/evaluate --trace`` output.

    python -m erlap_learner.misses DIR [DIR ...]      (each DIR holds evaluation.csv and evaluation_trace.csv)

Per DIR, over the objects of the trace (the ``*_pos`` fields other than the gripper's that move in some
episode; the goal places stay put):
  * the primitive types up to the first stage, by how many episodes ran them;
  * success by how far apart the first two objects were placed, in quartiles of that distance;
  * the first stage: the first primitive after which the share of the task's formula met rose. How far it
    moved each other object from where it was placed, and the success rate of the episodes where that was
    more than 2 cm against those where it was less than 1 cm;
  * for each failed episode, the objects' distances from their placements at the end.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

NUDGED, STILL = 0.02, 0.01      # m: moved by more than this counts as nudged, by less than this as untouched


def read(run: Path) -> tuple[dict[str, bool], dict[str, list[dict]], list[str]]:
    """The episodes' successes by seed, their trace rows by seed, and the trace's objects."""
    with open(run / 'evaluation.csv') as f:
        success = {r['seed']: r['success'] == 'True' for r in csv.DictReader(f)}
    rows = defaultdict(list)
    with open(run / 'evaluation_trace.csv') as f:
        for r in csv.DictReader(f):
            rows[r['seed']].append(r)
    fields = [c[:-2] for c in next(iter(rows.values()))[0] if c.endswith('_pos_x') and c != 'grip_pos_x']
    objects = [name for name in fields if any(distance(rs, name, len(rs) - 1) > 0 for rs in rows.values())]
    return success, rows, objects


def position(row: dict, name: str) -> np.ndarray:
    return np.array([float(row[f'{name}_{axis}']) for axis in 'xyz'])


def distance(rows: list[dict], name: str, k: int) -> float:
    """How far ``name`` was from where it was placed after row ``k`` (row 0: the episode's first state)."""
    return float(np.linalg.norm(position(rows[k], name) - position(rows[0], name)))


def first_stage(rows: list[dict]) -> int | None:
    """The row after whose primitive the formula's share first rose; None if it never did."""
    return next((k for k, r in enumerate(rows) if k and float(r['progress']) > 0), None)


def stage_nudges(rows: list[dict], objects: list[str], k: int | None) -> dict[str, float]:
    """How far the first stage (after row ``k``) moved each object but the one it was about (the one it moved
    most)."""
    if k is None:
        return {}
    moved = {name: distance(rows, name, k) for name in objects}
    about = max(moved, key=moved.get)
    return {name: d for name, d in moved.items() if name != about}


def report(run: Path) -> list[str]:
    success, rows, objects = read(run)
    seeds = list(rows)
    ok = np.array([success[s] for s in seeds])
    lines = [f'{run}: {ok.sum()} of {len(ok)} episodes reached the goal; objects {", ".join(objects)}']
    if len(objects) >= 2:
        a, b = objects[:2]
        apart = np.array([np.linalg.norm(position(rows[s][0], a)[:2] - position(rows[s][0], b)[:2]) for s in seeds])
        edges = np.quantile(apart, (0, 0.25, 0.5, 0.75, 1))
        for lo, hi in zip(edges[:-1], edges[1:]):
            inside = (apart >= lo) & ((apart < hi) | (hi == edges[-1]))      # each episode in one quartile
            lines.append(f'  {a} and {b} placed {100 * lo:.1f}-{100 * hi:.1f} cm apart: {inside.sum()} episodes, '
                         f'{(~ok[inside]).sum()} failed')
    stages = {s: first_stage(rows[s]) for s in seeds}
    ways = Counter(' '.join(r['type'] for r in rows[s][1:k + 1]) for s, k in stages.items() if k)
    lines.append('  the primitives up to the first stage: '
                 + ', '.join(f'{way} ({n})' for way, n in ways.most_common()) if ways else '  no stage met')
    nudges = {s: stage_nudges(rows[s], objects, stages[s]) for s in seeds}
    for name in objects:
        moved = [(n[name], success[s]) for s, n in nudges.items() if name in n]
        if moved:
            d, won = np.array([m for m, _ in moved]), np.array([w for _, w in moved])
            lines.append(f'  {name}, where the first stage was about another object: moved by it > '
                         f'{100 * NUDGED:.0f} cm in {(d > NUDGED).sum()} episodes ({rate(won[d > NUDGED])} reached '
                         f'the goal), < {100 * STILL:.0f} cm in {(d < STILL).sum()} ({rate(won[d < STILL])})')
    for s in seeds:
        if not success[s]:
            ends = ', '.join(f'{name} {100 * distance(rows[s], name, len(rows[s]) - 1):.0f} cm' for name in objects)
            lines.append(f'  missed {s} (share {float(rows[s][-1]["progress"]):.2f}): from its placement at the '
                         f'end {ends}')
    return lines


def rate(won: np.ndarray) -> str:
    return f'{100 * won.mean():.0f} %' if len(won) else '-'


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('runs', nargs='+', type=Path, help='directories with evaluation.csv and evaluation_trace.csv')
    args = parser.parse_args(argv)
    for run in args.runs:
        if not (run / 'evaluation_trace.csv').is_file():
            print(f'misses: {run} has no evaluation_trace.csv (scripts/evaluate --trace writes it)', file=sys.stderr)
            return 1
        print('\n'.join(report(run)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
