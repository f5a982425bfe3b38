"""Whether each task's cells meet the goal that results/grid.yaml sets a table, rendered into docs/<table>.md.

A goal names the variants it judges, the seeds each task needs, the evaluation success every seed must
reach, and optionally a mean per task (the paper's figure: ``mean: paper``) and an average over the tasks.
A task is *missed* as soon as its records rule the goal out (a seed below the floor, or a mean that the
seeds still to run could not lift to the target even at 100 %), *open* while seeds remain, else *met*; a
lever that the grid runs on fewer seeds than the goal needs is *not judged* once those have run.
"""

from __future__ import annotations

import numpy as np

from results import seed_count


def rates_of(records: list[dict], task: str, variant: str) -> list[tuple[int, float]]:
    """(seed, evaluation success %) of each record of a cell, by seed."""
    return sorted((r['seed'], 100 * r['evaluation']['success_rate']) for r in records
                  if r['task'] == task and r['variant'] == variant)


def verdict(rates: list[tuple[int, float]], seeds: int, floor: float, target: float | None,
            scheduled: int | None = None) -> str:
    """'met', 'open (n of seeds)', 'missed: why' or, for a lever the grid runs on fewer seeds than the goal
    needs (``scheduled``), 'not judged (n of seeds)' once those have run."""
    low = [f'seed {s} at {x:.0f} %' for s, x in rates if x < floor]
    if low:
        return 'missed: ' + ', '.join(low)
    values = [x for _, x in rates]
    if target is not None:
        best = (sum(values) + 100.0 * max(seeds - len(values), 0)) / max(seeds, len(values), 1)
        if best < target:
            return f'missed: mean {np.mean(values):.1f} < {target:g}'
    if len(values) < seeds:
        done = scheduled is not None and len(values) >= scheduled
        return f'{"not judged" if done else "open"} ({len(values)} of {seeds} seeds)'
    return 'met' if target is None else f'met (mean {np.mean(values):.1f})'


def section(spec: dict, records: list[dict]) -> list[str]:
    """The goal in words, then a row per judged variant with each task's verdict and the average's."""
    goal = spec.get('goal')
    if not goal:
        return []
    tasks, floor, seeds = list(spec['tasks']), goal['every_seed'], goal['seeds']
    targets = spec['paper']['ERLAP'] if goal.get('mean') == 'paper' else [None] * len(tasks)
    words = [f'evaluation success ≥ {floor:g} % on each of {seeds} seeds per task']
    if goal.get('mean') == 'paper':
        words.append("a mean over the seeds at or above the paper's ERLAP on each task")
    if goal.get('average') is not None:
        words.append(f"an average over the tasks ≥ {goal['average']:g} %")
    header = '| variant | ' + ' | '.join(spec['tasks'][t][0] for t in tasks) + ' | average |'
    lines = ['', '## The goal', '', 'This project\'s goal for the table: ' + '; '.join(words) + '. A task is missed '
             'once its records rule that out, open while seeds remain to run; not judged where the grid runs '
             'a lever on fewer seeds.', '', header,
             '|---' * (len(tasks) + 2) + '|']
    for variant in goal['variants']:
        cells, means = [], []
        for task, target in zip(tasks, targets):
            rates = rates_of(records, task, variant)
            scheduled = seed_count(spec, task, variant)
            cells.append(verdict(rates, seeds, floor, target, scheduled) if rates else   # '—': a lever the grid
                         'open (no seed yet)' if scheduled else '—')                     # runs elsewhere only
            means += [float(np.mean([x for _, x in rates]))] if rates else []
        lines.append(f'| {variant} | ' + ' | '.join(cells) + f' | {average_verdict(goal, means, len(tasks))} |')
    return lines + failures(records, goal, tasks)


def failures(records: list[dict], goal: dict, tasks: list[str]) -> list[str]:
    """How the failed evaluation episodes of each seed below the floor ended, where its record says (records
    made before evaluation.json counted them do not): what a miss is made of."""
    below = [r for r in records if r['variant'] in goal['variants'] and r['task'] in tasks
             and 100 * r['evaluation']['success_rate'] < goal['every_seed'] and r['evaluation'].get('failed')]
    lines = []
    for r in sorted(below, key=lambda r: (tasks.index(r['task']), r['variant'], r['seed'])):
        failed = r['evaluation']['failed']
        ended = ', '.join(f'{n} {ENDED[how]}' for how, n in failed['ended'].items() if n)
        quartiles = ' / '.join(f'{q:.2f}' for q in failed['return_quartiles'])
        shares = ', '.join(f'{n} at {share}' for share, n in failed.get('progress', {}).items())
        lines.append(f"- {r['task']} {r['variant']} seed {r['seed']}: {failed['episodes']} of "
                     f"{r['evaluation']['episodes']} evaluation episodes failed ({ended}); their returns' "
                     f"quartiles {quartiles}, {failed['primitives_mean']:.1f} primitives on average"
                     + (f"; the share of the task's formula they met: {shares}." if shares else '.'))
    return ['', 'How the failed evaluation episodes of the seeds below the floor ended:', '', *lines] if lines else []


ENDED = {'lost': 'with an object off the table', 'cap': 'at the cap L', 'executor': 'with the executor failing'}


def average_verdict(goal: dict, means: list[float], tasks: int) -> str:
    if not means:
        return '—'
    text = f'{np.mean(means):.2f}' + ('' if len(means) == tasks else f' ({len(means)} of {tasks} tasks)')
    if goal.get('average') is None:
        return text
    return text + (' ≥ ' if np.mean(means) >= goal['average'] else ' < ') + f"{goal['average']:g}"
