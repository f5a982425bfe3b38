"""ERLAP's env steps to 90 % against another variant's: medians, a bound past the budget, the rank-sum test."""

import math

import efficiency
import pytest
import render_table


def test_unreached_seeds_tie_above_every_seed_that_reached_90_percent():
    assert efficiency.midranks([300.0, 100.0, math.inf, 200.0, math.inf]).tolist() == [3, 1, 4.5, 2, 4.5]


def test_the_rank_sum_p_counts_the_random_splits_as_far_ahead_as_erlap():
    assert efficiency.rank_sum_p([1, 2, 3], [4, 5, 6]) == pytest.approx(1 / 20)   # the one split of 20
    assert efficiency.rank_sum_p([4, 5, 6], [1, 2, 3]) == 1.0
    # ERLAP's ranks 1, 3 (sum 4): of the 6 splits of 4 seeds, {1, 2} and {1, 3} lie this low
    assert efficiency.rank_sum_p([10, 30], [20, 40]) == pytest.approx(2 / 6)
    assert efficiency.rank_sum_p([10, math.inf], [math.inf, math.inf]) == pytest.approx(3 / 6)


def test_the_reduction_is_of_medians_with_a_bound_where_the_other_s_lies_past_the_budget():
    assert efficiency.fewer_steps([1_000, 2_000, 9_000], [4_000, 4_000, 5_000], 20_000) == '50 % fewer'
    assert efficiency.fewer_steps([6_000, 6_000], [4_000, 4_000], 20_000) == '50 % more'
    assert efficiency.fewer_steps([5_000, 5_000, 8_000], [9_000, math.inf, math.inf], 20_000) == '≥ 75 % fewer'
    assert efficiency.fewer_steps([math.inf, math.inf, 1], [3, 4, 5], 20_000) == "ERLAP's median not reached"
    assert efficiency.comparison([1_000], [2_000, 3_000], 20_000) == '—'         # one seed is no spread


def test_the_section_compares_every_variant_on_every_task_with_seeds_on_both_sides():
    spec = render_table.load_grid()['table2']

    def record(variant, seed, steps):
        return {'task': 'lift', 'variant': variant, 'seed': seed,
                'to_90': steps and {'total_env_steps': steps, 'rl_steps': 1, 'minutes': 1.0}}
    records = [record('ERLAP', 0, 6_000), record('ERLAP', 1, 8_000), record('ERLAP', 2, 7_000),
               record('MAPLE', 0, 14_000), record('MAPLE', 1, None), record('MAPLE', 2, 18_000),
               {**record('MAPLE', 3, 1), 'to_90': {'total_env_steps': None}},     # before the count: left out
               record('TRAPs', 0, 9_000)]
    lines = efficiency.section(spec, records)
    rows = [line for line in lines if line.startswith('| MAPLE') or line.startswith('| TRAPs')]
    assert rows == ['| MAPLE | 61 % fewer (p 0.05; 3 vs 3) | — | — | — |']       # 1 - 7,000 / 18,000
    assert lines[-1].startswith("The paper's: ERLAP needed 66.6 % fewer than MAPLE on LIF, 41.7 % fewer than MAPLE "
                                'on STA')
    assert efficiency.section(spec, records[:3]) == []
