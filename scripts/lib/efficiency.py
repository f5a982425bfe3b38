"""The paper's efficiency claim from the grid's records: how many fewer env steps ERLAP needs to 90 % training
success than each other variant, and whether the seeds' spread could explain the difference.

Medians, not means: a seed that never reached 90 % has no steps to average, but it is slower than every seed
that did, so it counts as infinitely many steps. The test is the one-sided exact permutation test of the
rank sum (Mann-Whitney): of all ways to split the pooled seeds into groups of ERLAP's size and the other's,
the share that puts ERLAP's rank sum as low as it is or lower. With 3 seeds against 3 the smallest p it can
give is 0.05; with 5 against 5, 0.004.
"""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np

BASE = 'ERLAP'


def steps_to_90(record: dict) -> float | None:
    """Total env steps to 90 % training success; inf where the run never reached it; None where its record
    predates the count."""
    if not record.get('to_90'):
        return math.inf
    return record['to_90'].get('total_env_steps')


def midranks(values: list[float]) -> np.ndarray:
    x = np.asarray(values, float)
    ranks = np.empty(len(x))
    ranks[x.argsort(kind='stable')] = np.arange(1, len(x) + 1)
    for v in np.unique(x):          # ties (unreached seeds above all) share their mean rank
        ranks[x == v] = ranks[x == v].mean()
    return ranks


def rank_sum_p(base: list[float], other: list[float]) -> float:
    """P(rank sum of a random split's first group <= that of ``base``): small where ``base`` is faster."""
    ranks = midranks([*base, *other])
    observed = ranks[:len(base)].sum()
    sums = [ranks[list(group)].sum() for group in combinations(range(len(ranks)), len(base))]
    return float(np.mean(np.asarray(sums) <= observed + 1e-9))


def fewer_steps(base: list[float], other: list[float], budget: int) -> str:
    """'34 % fewer' (or more): ERLAP's median against the other's; a bound where only the other's median
    lies past the budget; which median was not reached otherwise."""
    mb, mo = float(np.median(base)), float(np.median(other))
    if math.isinf(mb):
        return 'ERLAP\'s median not reached' if math.isfinite(mo) else 'neither median reached'
    if math.isinf(mo):
        return f'≥ {100 * (1 - mb / budget):.0f} % fewer'
    change = 1 - mb / mo
    return f'{100 * abs(change):.0f} % {"fewer" if change >= 0 else "more"}'


def comparison(base: list[float], other: list[float], budget: int) -> str:
    if len(base) < 2 or len(other) < 2:
        return '—'
    return f'{fewer_steps(base, other, budget)} (p {rank_sum_p(base, other):.2f}; {len(base)} vs {len(other)})'


def paper_line(spec: dict) -> list[str]:
    """The paper's own claims (grid.yaml's paper_fewer_steps: a figure over all its tasks, or one per task)."""
    said = []
    for variant, claim in spec.get('paper_fewer_steps', {}).items():
        if isinstance(claim, dict):
            said += [f'{x:g} % fewer than {variant} on {spec["tasks"][t][0]}' for t, x in claim.items()]
        else:
            said.append(f'{claim:g} % fewer than {variant} over its tasks')
    return ['', 'The paper\'s: ERLAP needed ' + ', '.join(said) + '.'] if said else []


def section(spec: dict, records: list[dict]) -> list[str]:
    """A row per other variant, a column per task: ERLAP's median steps to 90 % against the variant's."""
    def counted(task, variant):
        values = [steps_to_90(r) for r in records if r['task'] == task and r['variant'] == variant]
        return [v for v in values if v is not None]

    rows = []
    for variant in spec['variants']:
        if variant == BASE:
            continue
        cells = [comparison(counted(t, BASE), counted(t, variant), spec['tasks'][t][1]) for t in spec['tasks']]
        if any(c != '—' for c in cells):
            rows.append(f'| {variant} | ' + ' | '.join(cells) + ' |')
    if not rows:
        return []
    return ['', '## ERLAP\'s env steps to 90 % against the other variants', '',
            'How many fewer total env steps ERLAP\'s median run needed to reach 90 % training success than the '
            'other variant\'s median run (a run that never reached it counts as slower than all that did; "≥" '
            'where the other\'s median lies past the budget), and the one-sided exact permutation p of the rank '
            'sum: the share of random splits of the pooled seeds that put ERLAP this far ahead or further '
            '(scripts/lib/efficiency.py). Where p is large, the seeds\' spread could explain the difference.', '',
            '| against | ' + ' | '.join(spec['tasks'][t][0] for t in spec['tasks']) + ' |',
            '|---' * (len(spec['tasks']) + 1) + '|', *rows, *paper_line(spec)]
