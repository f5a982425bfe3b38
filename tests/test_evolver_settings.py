"""A task's own evolver defaults: what a grid cell runs with, what records keep, and what a change supersedes."""

import json
from pathlib import Path

import cell_record
import evolver_settings
import grid
import render_table
from test_grid import fake_run


def write_evolver_json(run: Path, reward_mode: str, **parameters) -> None:
    (run / 'evolver.json').write_text(json.dumps({'reward_mode': reward_mode, 'parameters': {
        'gene_frame': 'object', 'rank': 'fitness', 'keep_instantiated_successes': False, **parameters}}))


def test_a_cell_resolves_its_variant_s_options_over_the_task_s_own_defaults():
    assert evolver_settings.of_cell('dense', 'nut_assembly', 'ERLAP')['rank'] == 'success_first'
    assert evolver_settings.of_cell('dense', 'cleanup', 'ERLAP')['rank'] == 'fitness'
    # an option wins over the task's default; a sparse reward's defaults are the mode's
    assert evolver_settings.of_cell('dense', 'nut_assembly', 'ERLAP-fitness') == {
        'gene_frame': 'object', 'rank': 'fitness', 'keep_instantiated_successes': False}
    assert evolver_settings.of_cell('sparse', 'nut_assembly', 'ERLAP') == {
        'gene_frame': 'object', 'rank': 'progress', 'keep_instantiated_successes': True}
    assert evolver_settings.of_cell('dense', 'nut_assembly', 'ERLAP-world')['gene_frame'] == 'world'
    assert evolver_settings.of_cell('dense', 'nut_assembly', 'MAPLE') is None      # evolution off


def test_a_record_keeps_what_its_evolver_resolved(tmp_path):
    spec = render_table.load_grid()['table1']
    fake_run(tmp_path / 'run')
    write_evolver_json(tmp_path / 'run', 'dense', rank='success_first')
    record = cell_record.build_record(tmp_path / 'run', 'table1', spec, 'nut_assembly', 'ERLAP', 0)
    assert record['evolver'] == {'gene_frame': 'object', 'rank': 'success_first', 'keep_instantiated_successes': False}
    assert grid.done(record, spec, 'nut_assembly')
    assert not grid.done(record | {'evolver': record['evolver'] | {'rank': 'fitness'}}, spec, 'nut_assembly')
    fake_run(tmp_path / 'maple')                                   # evolution off: no evolver.json, no field
    maple = cell_record.build_record(tmp_path / 'maple', 'table1', spec, 'nut_assembly', 'MAPLE', 0)
    assert 'evolver' not in maple and grid.done(maple, spec, 'nut_assembly')


def test_records_from_before_a_task_s_default_rank_are_superseded_and_run_again(tmp_path, grid_root, monkeypatch,
                                                                                capsys):
    """Records without the field were made with their variant's options over the reward mode's defaults."""
    spec = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')['table1']
    fake_run(tmp_path / 'other')
    for variant in ('ERLAP', 'ERLAP-success', 'MAPLE'):
        record = cell_record.build_record(tmp_path / 'other', 'table1', spec, 'nut_assembly', variant, 0)
        cell_record.write_record(grid.record_path('table1', 'nut_assembly', variant, 0), record)
    cell_record.write_record(grid.record_path('table1', 'peg_insert', 'ERLAP', 0),
                             cell_record.build_record(tmp_path / 'other', 'table1', spec, 'peg_insert', 'ERLAP', 0))
    # a run stopped part way with its evolver by fitness: a resume would keep that rank, so it starts anew
    run = tmp_path / 'runs' / 'table1' / 'nut_assembly' / 'ERLAP-seed1'
    fake_run(run)
    (run / 'evaluation.json').unlink()
    write_evolver_json(run, 'dense')
    monkeypatch.setattr(grid, 'run_grid', lambda *a, **k: None)
    assert grid.main(['table1', '--tasks', 'nut_assembly,peg_insert', '--variants', 'ERLAP,ERLAP-success,MAPLE',
                      '--seeds', '0,1']) == 0
    out = capsys.readouterr().out
    assert 'nut_assembly ERLAP seed 0: record made with other learner params, cap L, evolver or learner settings' in out
    assert 'nut_assembly ERLAP seed 1: run made with' in out
    superseded = tmp_path / 'results' / 'table1' / 'nut_assembly' / 'superseded'
    assert [p.name for p in superseded.glob('*.json')] == ['ERLAP-seed0.json']
    assert (tmp_path / 'runs' / 'table1' / 'nut_assembly' / 'superseded' / 'ERLAP-seed1').is_dir()
    for variant in ('ERLAP-success', 'MAPLE'):           # the success rank was an option; MAPLE has no evolver
        assert grid.record_path('table1', 'nut_assembly', variant, 0).is_file()
    assert grid.record_path('table1', 'peg_insert', 'ERLAP', 0).is_file()
