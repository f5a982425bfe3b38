"""Each task's cells judged against the goal grid.yaml sets its table: missed as soon as the records rule it out."""

import goal
import render_table


def test_a_seed_below_the_floor_misses_the_goal_whatever_else_remains():
    assert goal.verdict([(0, 100.0), (2, 40.0)], seeds=3, floor=50, target=None) == 'missed: seed 2 at 40 %'


def test_a_task_stays_open_until_its_seeds_have_run_then_is_met():
    assert goal.verdict([(0, 99.0)], seeds=3, floor=95, target=None) == 'open (1 of 3 seeds)'
    assert goal.verdict([(0, 99.0), (1, 95.0), (2, 100.0)], seeds=3, floor=95, target=None) == 'met'
    assert goal.verdict([(k, 100.0) for k in range(5)], seeds=3, floor=95, target=None) == 'met'   # more seeds


def test_a_mean_that_the_seeds_left_could_not_lift_to_the_target_is_missed_early():
    assert goal.verdict([(0, 60.0)], seeds=3, floor=50, target=81.8) == 'open (1 of 3 seeds)'      # 86.7 at best
    assert goal.verdict([(0, 60.0), (1, 70.0)], seeds=3, floor=50, target=81.8) == 'missed: mean 65.0 < 81.8'
    assert goal.verdict([(0, 80.0), (1, 90.0), (2, 80.0)], seeds=3, floor=50, target=81.8) == 'met (mean 83.3)'


def test_the_section_judges_every_task_of_each_goal_variant_and_the_average():
    spec = {'tasks': {'lift': ['LIF', 20_000], 'stack': ['STA', 60_000]},
            'paper': {'ERLAP': [100.0, 100.0]}, 'variants': {'ERLAP': 3},
            'goal': {'variants': ['ERLAP'], 'seeds': 3, 'every_seed': 95, 'average': 99.27}}
    records = [{'task': 'lift', 'variant': 'ERLAP', 'seed': k, 'evaluation': {'success_rate': 1.0}} for k in range(3)]
    lines = goal.section(spec, records)
    assert lines[-1] == '| ERLAP | met | open (no seed yet) | 100.00 (1 of 2 tasks) ≥ 99.27 |'
    assert goal.section({k: v for k, v in spec.items() if k != 'goal'}, records) == []


def test_a_lever_the_grid_runs_on_some_tasks_only_is_open_there_and_not_judged_elsewhere():
    spec = {'tasks': {'lift': ['LIF', 20_000], 'stack': ['STA', 100_000]}, 'paper': {'ERLAP': [100.0, 81.8]},
            'variants': {'ERLAP': 3, 'ERLAP-progress': 0}, 'seeds_by_task': {'stack': {'ERLAP-progress': 3}},
            'goal': {'variants': ['ERLAP', 'ERLAP-progress'], 'seeds': 3, 'every_seed': 50, 'mean': 'paper'}}
    lines = goal.section(spec, [])
    assert lines[-2:] == ['| ERLAP | open (no seed yet) | open (no seed yet) | — |',
                          '| ERLAP-progress | — | open (no seed yet) | — |']


def test_a_lever_run_on_fewer_seeds_than_the_goal_needs_is_not_judged_once_they_have_run():
    assert goal.verdict([(1, 100.0)], seeds=3, floor=50, target=98.5, scheduled=0) == 'not judged (1 of 3 seeds)'
    assert goal.verdict([(0, 100.0)], seeds=3, floor=50, target=98.5, scheduled=3) == 'open (1 of 3 seeds)'
    assert goal.verdict([(0, 0.0)], seeds=3, floor=50, target=98.5, scheduled=1) == 'missed: seed 0 at 0 %'


def test_the_section_says_how_the_failed_episodes_of_each_seed_below_the_floor_ended():
    spec = {'tasks': {'lift': ['LIF', 20_000], 'cleanup': ['CUP', 100_000]}, 'paper': {'ERLAP': [100.0, 97.5]},
            'variants': {'ERLAP': 3}, 'goal': {'variants': ['ERLAP'], 'seeds': 3, 'every_seed': 95}}
    failed = {'episodes': 9, 'ended': {'lost': 2, 'cap': 7, 'executor': 0}, 'return_quartiles': [0.5, 0.5, 0.52],
              'primitives_mean': 6.8}
    records = [{'task': 'cleanup', 'variant': 'ERLAP', 'seed': 1,
                'evaluation': {'episodes': 100, 'success_rate': 0.91, 'failed': failed}},
               {'task': 'cleanup', 'variant': 'ERLAP', 'seed': 0,       # above the floor: not listed
                'evaluation': {'episodes': 100, 'success_rate': 0.97, 'failed': {**failed, 'episodes': 3}}},
               {'task': 'lift', 'variant': 'ERLAP', 'seed': 2,          # an older record: nothing to say
                'evaluation': {'episodes': 100, 'success_rate': 0.5}},
               {'task': 'cleanup', 'variant': 'ERLAP', 'seed': 2,       # one that counted the formula's shares
                'evaluation': {'episodes': 100, 'success_rate': 0.82,
                               'failed': {**failed, 'progress': {'0.40': 7, '0.70': 2}}}}]
    lines = goal.section(spec, records)
    assert lines[-2] == ('- cleanup ERLAP seed 1: 9 of 100 evaluation episodes failed (2 with an object off the '
                         "table, 7 at the cap L); their returns' quartiles 0.50 / 0.50 / 0.52, 6.8 primitives on "
                         'average.')
    assert lines[-1].endswith("average; the share of the task's formula they met: 7 at 0.40, 2 at 0.70.")
    assert sum(line.startswith('- ') for line in lines) == 2


def test_both_tables_declare_a_goal_whose_variants_they_run():
    for spec in render_table.load_grid().values():
        assert set(spec['goal']['variants']) <= set(spec['variants'])
