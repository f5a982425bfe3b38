"""A task's own learner defaults (the success lower bound): what a grid cell runs with, what records keep, and
what a change supersedes."""

import json
from pathlib import Path

import cell_record
import grid
import learner_settings
import render_table
from compare import VARIANTS
from erlap_learner.sac import SACConfig
from erlap_sim.tasks import TASKS
from test_grid import fake_run


def task_run(run: Path, task: str) -> None:
    """fake_run's, on ``task`` with its cap L."""
    fake_run(run)
    config = json.loads((run / 'config.json').read_text())
    (run / 'config.json').write_text(json.dumps(config | {'task': task, 'reward_mode': 'dense',
                                                          'max_length': TASKS[task].max_execution_length}))


def write_learner_json(run: Path, bound: bool) -> None:
    (run / 'learner.json').write_text(json.dumps({'sac': {'success_lower_bound': bound, 'gamma': 0.9}}))


def test_the_task_s_default_is_dense_cleanup_s_alone():
    assert SACConfig.defaults('dense', 'cleanup')['success_lower_bound'] is True
    assert SACConfig.defaults('dense+ltl', 'cleanup')['success_lower_bound'] is True     # TRAPs' guidance too
    for mode, task in (('sparse', 'cleanup'), ('dense', 'lift'), ('dense', '')):
        assert SACConfig.defaults(mode, task)['success_lower_bound'] is False, (mode, task)
    # every other field is the dataclass's
    assert {k: v for k, v in SACConfig.defaults('dense', 'cleanup').items() if k != 'success_lower_bound'} == \
        {k: v for k, v in SACConfig.defaults('dense').items() if k != 'success_lower_bound'}


def test_a_cell_resolves_its_variant_s_options_over_the_task_s_defaults():
    assert learner_settings.of_cell('dense', 'cleanup', 'ERLAP') == {'success_lower_bound': True}
    assert learner_settings.of_cell('dense', 'cleanup', 'MAPLE') == {'success_lower_bound': True}
    assert learner_settings.of_cell('dense', 'stack', 'ERLAP') == {'success_lower_bound': False}
    assert learner_settings.of_cell('dense', 'stack', 'ERLAP-bound') == {'success_lower_bound': True}
    assert learner_settings.of_cell('dense', 'cleanup', 'TD3') == {}         # its agent has no such bound
    assert learner_settings.of_made({'train_options': VARIANTS['TD3'][0]}, 'TD3') == {}


def test_a_record_keeps_what_its_learner_resolved(tmp_path):
    spec = render_table.load_grid()['table1']
    task_run(tmp_path / 'run', 'cleanup')
    write_learner_json(tmp_path / 'run', True)
    record = cell_record.build_record(tmp_path / 'run', 'table1', spec, 'cleanup', 'ERLAP', 0)
    assert record['learner'] == {'success_lower_bound': True}
    assert grid.current(record, spec, 'cleanup', 'ERLAP')
    assert not grid.current(record | {'learner': {'success_lower_bound': False}}, spec, 'cleanup', 'ERLAP')


def test_a_record_from_before_the_field_had_the_bound_only_where_its_options_said_so():
    assert learner_settings.of_made({'train_options': []}, 'ERLAP') == {'success_lower_bound': False}
    assert learner_settings.of_made({'train_options': ['--success-lower-bound']}, 'ERLAP-bound') == \
        {'success_lower_bound': True}


def test_a_run_without_learner_json_will_resolve_its_options_over_the_task_s_defaults(tmp_path):
    run = tmp_path / 'run'
    run.mkdir()
    assert learner_settings.of_run(run) is None                 # no run there
    config = {'task': 'cleanup', 'reward_mode': 'dense', 'success_lower_bound': None}
    (run / 'config.json').write_text(json.dumps(config))
    assert learner_settings.of_run(run) == {'success_lower_bound': True}
    (run / 'config.json').write_text(json.dumps(config | {'success_lower_bound': False}))     # given, or an old run
    assert learner_settings.of_run(run) == {'success_lower_bound': False}
    write_learner_json(run, True)                               # what the learner wrote wins
    assert learner_settings.of_run(run) == {'success_lower_bound': True}
    (run / 'config.json').write_text(json.dumps(config | {'algorithm': 'td3'}))
    assert learner_settings.of_run(run) == {}


def test_records_from_before_cleanup_s_bound_are_superseded_and_run_again(tmp_path, grid_root, monkeypatch, capsys):
    spec = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')['table1']
    for task in ('cleanup', 'stack'):
        task_run(tmp_path / task, task)
    for task, variant in (('cleanup', 'ERLAP'), ('cleanup', 'ERLAP-bound'), ('stack', 'ERLAP')):
        record = cell_record.build_record(tmp_path / task, 'table1', spec, task, variant, 0)
        del record['learner']                                   # records made before the field
        cell_record.write_record(grid.record_path('table1', task, variant, 0), record)
    monkeypatch.setattr(grid, 'run_grid', lambda *a, **k: None)
    assert grid.main(['table1', '--tasks', 'cleanup,stack', '--variants', 'ERLAP,ERLAP-bound', '--seeds', '0']) == 0
    assert 'cleanup ERLAP seed 0: record made with other learner params, cap L, evolver or learner settings' in \
        capsys.readouterr().out
    superseded = tmp_path / 'results' / 'table1' / 'cleanup' / 'superseded'
    assert [p.name for p in superseded.glob('*.json')] == ['ERLAP-seed0.json']
    assert grid.record_path('table1', 'cleanup', 'ERLAP-bound', 0).is_file()     # the bound was its option
    assert grid.record_path('table1', 'stack', 'ERLAP', 0).is_file()
