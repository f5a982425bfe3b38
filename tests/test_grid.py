"""The table grid: records from finished runs, the resume logic, and docs/table*.md rendered from the records."""

import csv
import json
import shutil
import time
from pathlib import Path

import cell_record
import grid
import pytest
import render_table
import yaml

from results import read_records

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize('table', ['table1', 'table2'])
def test_the_committed_table_is_what_its_records_render(tmp_path, table):
    shutil.copytree(ROOT / 'results', tmp_path / 'results')
    (tmp_path / 'docs').mkdir()
    spec = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')[table]
    rendered = render_table.render(table, spec, tmp_path).read_text()
    assert rendered == (ROOT / 'docs' / f'{table}.md').read_text(), \
        f'docs/{table}.md is stale: run scripts/reproduce {table} --render'
    records = read_records(tmp_path, table)
    assert all(r['table'] == table and r['task'] in spec['tasks'] and r['variant'] in spec['variants']
               for r in records)


def fake_run(run: Path, episodes: int = 300, evaluation: float = 0.97, rl_steps: int = 10_000) -> None:
    """What scripts/train leaves, in small: episodes.csv, evaluation, summary, config, the bag's audit."""
    (run / 'bag' / 'audit').mkdir(parents=True)
    with open(run / 'episodes.csv', 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['episode', 'rl_steps', 'evolver_steps', 'low_level_steps', 'return', 'success', 'primitives',
                    'wall_s'])
        for k in range(1, episodes + 1):       # success from episode 150 on
            w.writerow([k, 5 * k, 5 * k - 2, 100 * k, 0.9 if k >= 150 else 0.1, int(k >= 150), 5, 2.0 * k])
    (run / 'evaluation.json').write_text(json.dumps({'episodes': 100, 'success_rate': evaluation,
                                                     'return_mean': 0.9, 'return_std': 0.01}))
    (run / 'summary.json').write_text(json.dumps({'interrupted': False, 'wall_minutes': 12.5, 'restarts': {'sim1': 1},
                                                  'cpu': {'model': 'AMD EPYC', 'flags': ['avx2', 'fma']},
                                                  'update_precision': 'float32'}))
    (run / 'config.json').write_text(json.dumps({'commit': 'abc1234', 'task': 'lift', 'rl_steps': rl_steps}))
    (run / 'bag' / 'audit' / 'summary.json').write_text(json.dumps({'by_source': {'rl': 1500, 'p_s': 700,
                                                                                  'p_d': 798},
                                                                    'first_success': {'env_steps': 412,
                                                                                      'source': 'p_d'}}))
    with open(run / 'bag' / 'audit' / 'proportion.csv', 'w') as f:
        f.write('transitions,proportion\n' + ''.join(f'{500 * k},{0.1 * k}\n' for k in range(1, 7)))


def test_a_finished_run_leaves_a_record_with_counted_steps(tmp_path):
    spec = render_table.load_grid()['table1']
    fake_run(tmp_path / 'run')
    record = cell_record.build_record(tmp_path / 'run', 'table1', spec, 'lift', 'ERLAP', 1)
    assert record['env_steps'] == {'rl': 1500, 'p_s': 700, 'p_d': 798, 'total': 2998}
    # 90 % of the last 100 episodes first at episode 239: 5 * 239 RL steps and 5 * 239 - 2 of the evolver's
    assert record['to_90'] == {'total_env_steps': 10 * 239 - 2, 'rl_steps': 5 * 239, 'minutes': round(2 * 239 / 60, 2)}
    assert record['evaluation']['success_rate'] == 0.97 and record['budget_env_steps'] == spec['tasks']['lift'][1]
    assert record['commit'] == 'abc1234' and record['cpu']['model'] == 'AMD EPYC' and record['restarts'] == 1
    assert len(record['curve']) <= cell_record.CURVE_POINTS + 1 and record['curve'][-1][0] == 10 * 300 - 2
    assert record['proportion'][-1] == [3000, 0.6]
    assert record['first_success'] == {'env_steps': 412, 'source': 'p_d'}
    assert 'started' not in record                     # it ran on one commit and CPU


def test_a_run_resumed_on_other_code_names_both_commits(tmp_path):
    fake_run(tmp_path / 'run')
    config = json.loads((tmp_path / 'run' / 'config.json').read_text())
    config['started'] = {'commit': 'f00d123', 'cpu': None}
    (tmp_path / 'run' / 'config.json').write_text(json.dumps(config))
    spec = render_table.load_grid()['table1']
    record = cell_record.build_record(tmp_path / 'run', 'table1', spec, 'lift', 'ERLAP', 1)
    assert record['started']['commit'] == 'f00d123' and record['commit'] == 'abc1234'
    assert '| f00d123, then abc1234 |' in render_table.cell_line(record)


def test_the_first_success_renders_per_cell_and_per_task(tmp_path):
    fake_run(tmp_path / 'run')
    spec = render_table.load_grid()['table1']
    record = cell_record.build_record(tmp_path / 'run', 'table1', spec, 'lift', 'ERLAP', 1)
    assert render_table.first_success(record) == '412 (p_d)'
    assert render_table.first_success({**record, 'first_success': None}) == 'none'
    spec = {'tasks': {'lift': ['LIF', 20000], 'stack': ['STA', 60000]}}
    others = [{**record, 'first_success': {'env_steps': 812, 'source': 'rl'}}, {**record, 'first_success': None}]
    assert render_table.first_success_row('ERLAP', spec, [record, *others]) == '| ERLAP | 612 ± 200 (2/3) | — |'
    del record['first_success']                       # a record made before the audit counted it
    assert render_table.first_success(record) == '?'
    assert render_table.first_success_row('ERLAP', spec, [record]) == '| ERLAP | ? | — |'


def test_the_sparse_table_plots_training_success_where_traps_return_holds_its_ltl_reward():
    grid_spec = render_table.load_grid()
    assert render_table.curves_of(grid_spec['table2'])[:2] == (1, 'training success')
    assert render_table.curves_of(grid_spec['table1'])[:2] == (2, 'training return')
    record = {'curve': [[100, 0.5, 1.2], [200, 1.0, 1.5]]}      # [env steps, success, return with the bonus]
    series, = render_table.figure_series('curves', 1, [record])
    assert series.tolist() == [[100, 0.5], [200, 1.0]]
    assert render_table.variant_label('TRAPs', grid_spec['table1']) == 'TRAPs (return + LTL reward)'
    assert render_table.variant_label('TRAPs', grid_spec['table2']) == 'TRAPs'
    assert render_table.variant_label('ERLAP', grid_spec['table1']) == 'ERLAP'


def test_the_grid_runs_only_cells_without_a_record(tmp_path, grid_root, capsys):
    # seed 0 has a record; seed 1 finished but the command stopped before writing it; seed 2 never ran
    spec = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')['table1']
    steps = grid.learner_rl_steps(spec, 'lift', 'ERLAP')
    fake_run(tmp_path / 'runs' / 'table1' / 'lift' / 'ERLAP-seed1', rl_steps=steps)
    fake_run(tmp_path / 'other')
    cell_record.write_record(tmp_path / 'results' / 'table1' / 'lift' / 'ERLAP-seed0.json',
                             cell_record.build_record(tmp_path / 'other', 'table1', spec, 'lift', 'ERLAP', 0))
    assert grid.main(['table1', '--tasks', 'lift', '--variants', 'ERLAP', '--seeds', '0,1,2', '--dry-run']) == 0
    out = capsys.readouterr().out
    assert '2 of 3 cells done; 1 to run' in out and 'lift ERLAP seed 2' in out
    assert grid.main(['table1', '--tasks', 'lift', '--variants', 'ERLAP', '--seeds', '0,1', '--dry-run']) == 0
    assert '2 of 2 cells done; 0 to run' in capsys.readouterr().out
    assert (tmp_path / 'results' / 'table1' / 'lift' / 'ERLAP-seed1.json').is_file()
    assert '| ERLAP | 97.0 ± 0.0 (2) |' in (tmp_path / 'docs' / 'table1.md').read_text()
    command = grid.train_command(tmp_path / 'r', spec, 'lift', 'ERLAP', 2, resume=False)
    steps = command[command.index('--rl-steps') + 1]
    assert int(steps) == spec['tasks']['lift'][1] // 2      # ERLAP's learner runs half the budget
    td3 = grid.train_command(tmp_path / 'r', spec, 'lift', 'TD3', 0, resume=True)
    assert td3[-6:] == ['--resume', '--no-evolver', '--library', 'atomic', '--algorithm', 'td3']
    assert int(td3[td3.index('--rl-steps') + 1]) == spec['tasks']['lift'][1]


def test_a_task_can_ask_more_seeds_of_a_variant_than_the_table_gives_it():
    spec = {'tasks': {'lift': ['LIF', 100], 'stack': ['STA', 100]}, 'variants': {'ERLAP': 3, 'SAC': 1},
            'seeds_by_task': {'lift': {'ERLAP': 5}}}
    assert grid.cells(spec) == [*[('lift', 'ERLAP', k) for k in range(5)], ('lift', 'SAC', 0),
                                *[('stack', 'ERLAP', k) for k in range(3)], ('stack', 'SAC', 0)]
    assert grid.cells(spec, tasks=['lift'], variants=['ERLAP'], seeds=[3, 4]) == [('lift', 'ERLAP', 3),
                                                                                 ('lift', 'ERLAP', 4)]


def lay_over(root: Path, task: str, params_file: str) -> dict:
    """grid.yaml's table1 in ``root`` with ``params_file`` laid over ``task``'s learner; returns the table."""
    path = root / 'results' / 'grid.yaml'
    spec = yaml.safe_load(path.read_text())
    spec['table1']['learner_params'] = {task: [params_file]}
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return spec['table1']


def test_a_cell_made_with_other_learner_params_is_superseded_and_runs_again(tmp_path, grid_root, monkeypatch, capsys):
    spec = lay_over(tmp_path, 'stack', 'ros2_ws/src/erlap_learner/config/more_updates.yaml')
    assert grid.settings(spec, 'stack') == ['more_updates.yaml']
    # seed 0 has a record at the learner's defaults; seed 1 a finished run at them; seed 2 a current record
    fake_run(tmp_path / 'other')
    old = cell_record.build_record(tmp_path / 'other', 'table1', spec, 'stack', 'ERLAP', 0) | {'learner_params': []}
    cell_record.write_record(grid.record_path('table1', 'stack', 'ERLAP', 0), old)
    fake_run(tmp_path / 'runs' / 'table1' / 'stack' / 'ERLAP-seed1')
    cell_record.write_record(grid.record_path('table1', 'stack', 'ERLAP', 2),
                             cell_record.build_record(tmp_path / 'other', 'table1', spec, 'stack', 'ERLAP', 2))
    assert grid.main(['table1', '--tasks', 'stack', '--variants', 'ERLAP', '--dry-run']) == 0
    out = capsys.readouterr().out
    assert '1 of 3 cells done; 2 to run' in out
    assert 'record made with other learner params, cap L, evolver or learner settings, to be set aside' in out
    assert grid.record_path('table1', 'stack', 'ERLAP', 0).is_file()     # a dry run moves nothing
    monkeypatch.setattr(grid, 'run_grid', lambda *a, **k: None)
    assert grid.main(['table1', '--tasks', 'stack', '--variants', 'ERLAP']) == 0
    assert not grid.record_path('table1', 'stack', 'ERLAP', 0).is_file()
    assert (tmp_path / 'results' / 'table1' / 'stack' / 'superseded' / 'ERLAP-seed0.json').is_file()
    assert (tmp_path / 'runs' / 'table1' / 'stack' / 'superseded' / 'ERLAP-seed1' / 'config.json').is_file()
    assert not (tmp_path / 'runs' / 'table1' / 'stack' / 'ERLAP-seed1').exists()     # it starts anew
    render_table.render('table1', spec, tmp_path, with_figures=False)
    table = (tmp_path / 'docs' / 'table1.md').read_text()
    assert '| ERLAP | — | — | — | — | — | 97.0 ± 0.0 (1) |' in table
    assert '## Superseded cells' in table
    assert '(total 2,998) | 12 min | abc1234 | AMD EPYC, float32 | defaults | 60,000 |' in table


def test_a_raised_budget_continues_finished_runs_from_their_checkpoints(tmp_path, grid_root, monkeypatch, capsys):
    spec = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')['table1']
    budget, steps = spec['tasks']['lift'][1], grid.learner_rl_steps(spec, 'lift', 'ERLAP')
    runs = tmp_path / 'runs' / 'table1' / 'lift'
    # seed 0: a record and its finished run, both of half the budget; seed 1: a record of the budget;
    # seed 2: a finished run of more RL steps than the budget gives, with no record
    for seed, rl_steps in ((0, steps // 2), (1, steps), (2, 2 * steps)):
        fake_run(runs / f'ERLAP-seed{seed}', rl_steps=rl_steps)
        (runs / f'ERLAP-seed{seed}' / 'checkpoints').mkdir()
        (runs / f'ERLAP-seed{seed}' / 'checkpoints' / 'learner.pt').write_bytes(b'saved')
        if seed < 2:
            record = cell_record.build_record(runs / f'ERLAP-seed{seed}', 'table1', spec, 'lift', 'ERLAP', seed)
            cell_record.write_record(grid.record_path('table1', 'lift', 'ERLAP', seed),
                                     record | {'budget_env_steps': budget // 2 if seed == 0 else budget})
    started = []
    monkeypatch.setattr(grid, 'run_grid', lambda tables, todo, jobs, domain, **_: started.extend(todo))
    assert grid.main(['table1', '--tasks', 'lift', '--variants', 'ERLAP', '--seeds', '0,1,2']) == 0
    out = capsys.readouterr().out
    assert f'seed 0: record of a {budget // 2:,}-step budget' in out and f'continued to {steps:,}' in out
    assert '1 of 3 cells done; 2 to run' in out
    assert started == [('table1', 'lift', 'ERLAP', 0), ('table1', 'lift', 'ERLAP', 2)]
    assert (tmp_path / 'results' / 'table1' / 'lift' / 'superseded' / 'ERLAP-seed0.json').is_file()
    seed0 = runs / 'ERLAP-seed0'
    assert (seed0 / 'summary.json').is_file() and not grid.finished(seed0)       # it resumes, its time adds up
    assert grid.prepare(seed0, None) is True and (seed0 / 'episodes.csv').is_file()  # kept, to go on from
    assert (runs / 'superseded' / 'ERLAP-seed2').is_dir() and not (runs / 'ERLAP-seed2').exists()
    assert grid.record_path('table1', 'lift', 'ERLAP', 1).is_file()


def test_each_operator_s_offspring_that_reached_the_goal_are_summed_over_a_task_s_runs(tmp_path):
    spec = render_table.load_grid()['table1']
    records = []
    for seed, (k, n) in enumerate(((3, 10), (1, 10))):
        fake_run(tmp_path / f'r{seed}')
        summary = tmp_path / f'r{seed}' / 'bag' / 'audit' / 'summary.json'
        audit = json.loads(summary.read_text()) | {'offspring_by_operator': {
            'crossover': {'offspring': n, 'reached_goal': k}, 'mutation_gauss': {'offspring': 5, 'reached_goal': 0}}}
        summary.write_text(json.dumps(audit))
        records.append(cell_record.build_record(tmp_path / f'r{seed}', 'table1', spec, 'lift', 'ERLAP', seed))
    lines = render_table.operators_section(spec, records)
    assert lines[-1] == '| lift | 2 | 4 / 20 (20 %) | — | — | — | 0 / 10 (0 %) |'
    assert render_table.operators_section(spec, [r | {'offspring_by_operator': {}} for r in records]) == []


def test_a_running_cell_s_progress_is_its_counted_env_steps_and_recent_training_success(tmp_path):
    assert grid.progress(tmp_path / 'nothing yet', 20_000) == 'starting'
    fake_run(tmp_path / 'run')          # 300 episodes, successful from episode 150 on
    # its last 100 episodes ran 990 env steps in 198 s: 17,002 more take 57 min
    assert grid.progress(tmp_path / 'run', 20_000) == ('2,998 of 20,000 env steps (15%), training success 100% '
                                                       'over the last 100 episodes, ~57 min left')
    assert grid.progress(tmp_path / 'run', 2_000).endswith('over the last 100 episodes')     # past its budget
    assert grid.progress(tmp_path / 'run', 20_000, window=300).startswith('2,998') and '50%' in grid.progress(
        tmp_path / 'run', 20_000, window=300)


def test_the_grid_says_where_each_running_cell_stands(tmp_path, grid_root, monkeypatch, capsys):
    """Every report_every s a line per running cell, from the episodes its run has logged so far."""
    import sys
    stand_in = ('import pathlib, sys, time\n'
                'run = pathlib.Path(sys.argv[1]); run.mkdir(parents=True)\n'
                "(run / 'episodes.csv').write_text('episode,rl_steps,evolver_steps,success\\n1,40,35,1\\n')\n"
                'time.sleep(4); sys.exit(1)\n')
    monkeypatch.setattr(grid, 'train_command', lambda run, *a, **k: [sys.executable, '-c', stand_in, str(run)])
    tables = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')
    grid.run_grid(tables, [('table1', 'lift', 'ERLAP', 0)], jobs=1, base_domain=90, report_every=1.0)
    out, err = capsys.readouterr()
    budget = tables['table1']['tasks']['lift'][1]
    assert f'table1 lift ERLAP seed 0, 0 min: 75 of {budget:,} env steps' in out and 'training success 100%' in out
    assert 'table1 lift ERLAP seed 0: failed (exit 1)' in err
    assert not list((tmp_path / 'results').glob('table1/*/*.json'))      # a failed run leaves no record


def test_with_a_deadline_the_grid_starts_only_the_cells_that_fit_before_it(tmp_path, grid_root, monkeypatch, capsys):
    import sys
    ran = []
    monkeypatch.setattr(grid, 'train_command', lambda run, spec, task, variant, seed, resume: ran.append(
        (task, variant, seed)) or [sys.executable, '-c', 'import sys; sys.exit(1)'])
    tables = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')
    long, short, unknown = (('table1', task, variant, 0) for task, variant in (('stack', 'ERLAP'), ('lift', 'ERLAP'),
                                                                                ('lift', 'TD3')))
    now = time.monotonic()
    assert grid.next_cell([long, short], {long: 90.0, short: 20.0}, now + 30 * 60, now) == short
    assert grid.next_cell([long, short], {long: 90.0, short: 20.0}, None, now) == long     # no deadline
    assert grid.next_cell([long, unknown], {long: 90.0, unknown: None}, now + 60 * 60, now) is None
    middle = ('table2', 'pick_place', 'ERLAP', 0)
    forecast = {long: 90.0, short: 20.0, middle: 45.0, unknown: None}
    assert grid.schedule(list(forecast), forecast, jobs=2, within=100) == [long, short, middle]
    assert grid.schedule(list(forecast), forecast, jobs=1, within=100) == [long]
    todo = [long, short, unknown]
    grid.run_grid(tables, todo, jobs=2, base_domain=90, minutes={long: 90.0, short: 20.0, unknown: None},
                  deadline=time.monotonic() + 30 * 60)
    assert ran == [short[1:]] and todo == [long, unknown]
    assert 'no cell left fits in the time given: 2 remain' in capsys.readouterr().out


def test_resumed_cells_run_first_then_erlap_s_then_the_largest_budgets(tmp_path, grid_root, capsys):
    spec = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')['table1']
    (grid.run_path('table1', 'lift', 'ERLAP', 1) / 'checkpoints').mkdir(parents=True)
    (grid.run_path('table1', 'lift', 'ERLAP', 1) / 'checkpoints' / 'learner.pt').write_bytes(b'')
    assert grid.main(['table1', '--tasks', 'lift,nut_assembly,stack', '--variants', 'ERLAP,MAPLE', '--seeds', '0,1',
                      '--dry-run']) == 0
    listed = [line.split(':')[0].strip() for line in capsys.readouterr().out.splitlines()[1:] if 'seed' in line]
    assert listed == [f'table1 {cell}' for cell in (
        'lift ERLAP seed 1', 'nut_assembly ERLAP seed 0', 'nut_assembly ERLAP seed 1', 'stack ERLAP seed 0',
        'stack ERLAP seed 1', 'lift ERLAP seed 0', 'nut_assembly MAPLE seed 0', 'nut_assembly MAPLE seed 1',
        'stack MAPLE seed 0', 'stack MAPLE seed 1', 'lift MAPLE seed 0', 'lift MAPLE seed 1')]
    assert spec['tasks']['nut_assembly'][1] > spec['tasks']['stack'][1] > spec['tasks']['lift'][1]


def test_one_call_runs_both_tables_the_largest_budgets_first(tmp_path, grid_root, capsys):
    tables = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')
    assert tables['table2']['tasks']['stack'][1] > tables['table1']['tasks']['stack'][1]
    assert grid.main(['--tasks', 'stack', '--variants', 'ERLAP', '--seeds', '0', '--dry-run']) == 0
    out = capsys.readouterr().out
    assert 'table1: 0 of 1 cells done; 1 to run' in out and 'table2: 0 of 1 cells done; 1 to run' in out
    listed = [line.split(':')[0].strip() for line in out.splitlines() if line.startswith('  ')]
    assert listed == ['table2 stack ERLAP seed 0', 'table1 stack ERLAP seed 0']
    with pytest.raises(SystemExit):
        grid.main(['table3', '--dry-run'])
    assert 'no table table3: the tables are table1, table2' in capsys.readouterr().err


def test_a_finished_cell_s_record_goes_to_its_own_table(tmp_path, grid_root, capsys):
    tables = render_table.load_grid(tmp_path / 'results' / 'grid.yaml')
    cell = ('table2', 'lift', 'MAPLE', 0)
    fake_run(grid.run_path(*cell))
    grid.end_cell(tables, cell, returncode=0, minutes=12.0)
    record = json.loads(grid.record_path(*cell).read_text())
    assert record['table'] == 'table2' and record['reward_mode'] == 'sparse'
    assert 'table2 lift MAPLE seed 0: done in 12 min, record written' in capsys.readouterr().out
    assert '| MAPLE | 97.0 ± 0.0 (1) |' in (tmp_path / 'docs' / 'table2.md').read_text()
    assert not list((tmp_path / 'results').glob('table1/*/*.json'))


def test_a_sigterm_to_the_grid_stops_its_runs_as_ctrl_c_would(tmp_path, grid_root, monkeypatch):
    """The runs get SIGINT (they save their state and end) and the grid returns 130, like a Ctrl-C."""
    import signal
    import sys
    import threading
    import time
    stand_in = ('import signal, sys, time, pathlib\n'
                'def stop(*_):\n    pathlib.Path(sys.argv[1]).write_text("saved")\n    sys.exit(0)\n'
                'signal.signal(signal.SIGINT, stop)\ntime.sleep(60)\n')
    monkeypatch.setattr(grid, 'train_command', lambda run, *a, **k: [sys.executable, '-c', stand_in,
                                                                   str(tmp_path / f'{run.name}.stopped')])
    started = threading.Timer(3.0, lambda: signal.raise_signal(signal.SIGTERM))
    started.start()
    t0 = time.monotonic()
    try:
        code = grid.main(['table1', '--tasks', 'lift', '--variants', 'ERLAP', '--jobs', '2'])
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    assert code == 130 and time.monotonic() - t0 < 30
    assert sorted(p.name for p in tmp_path.glob('*.stopped')) == ['ERLAP-seed0.stopped', 'ERLAP-seed1.stopped']
    assert not list((tmp_path / 'results').glob('table1/*/*.json'))      # nothing finished: no record


def test_a_task_s_learner_params_reach_every_variant_of_it():
    spec = render_table.load_grid()['table1'] | {'learner_params': {'stack': ['config/more_updates.yaml']}}
    stack = grid.train_command(Path('/tmp/run'), spec, 'stack', 'MAPLE', 0, resume=False)
    lift = grid.train_command(Path('/tmp/run'), spec, 'lift', 'MAPLE', 0, resume=False)
    assert stack[stack.index('--learner-params') + 1] == str(ROOT / 'config/more_updates.yaml')
    assert '--no-evolver' in stack and '--learner-params' not in lift


def test_records_made_with_the_file_that_became_the_task_s_default_stay_current(tmp_path):
    spec = render_table.load_grid()['table1']
    fake_run(tmp_path / 'run')
    (tmp_path / 'run' / 'learner.json').write_text(json.dumps({'sac': {'success_reward': 0.13}}))
    record = cell_record.build_record(tmp_path / 'run', 'table1', spec, 'stack', 'ERLAP', 0)
    assert record['success_reward'] == 0.13 and record['learner_params'] == [] and grid.done(record, spec, 'stack')
    legacy = record | {'success_reward': None, 'learner_params': ['ros2_ws/src/erlap_learner/config/'
                                                                  'absorbing_success.yaml']}
    assert grid.done(legacy, spec, 'stack') and render_table.success_reward_of(legacy) == 0.13
    assert render_table.success_reward_of(legacy | {'learner_params': []}) == 0.0
    other = legacy | {'learner_params': ['ros2_ws/src/erlap_learner/config/more_updates.yaml']}
    assert not grid.done(other, spec, 'stack')


def test_the_readme_s_results_table_is_what_the_records_render():
    text = (ROOT / 'README.md').read_text()
    block = text.split(render_table.README_BEGIN, 1)[1].split(render_table.README_END, 1)[0]
    assert block.strip().splitlines() == render_table.summary_table(render_table.load_grid()), \
        'the README results table is stale: run scripts/reproduce table1 --render'


def test_a_run_s_commit_counts_changed_code_but_not_the_documents_the_grid_renders(tmp_path):
    import subprocess

    from results import git_commit

    def git(*args):
        subprocess.run(['git', '-C', str(tmp_path), *args], check=True, capture_output=True)
    for path in ('docs/table1.md', 'README.md', 'results/table1/lift/ERLAP-seed0.json', 'scripts/lib/train.py'):
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text('first\n')
    git('init', '-q')
    git('add', '.')
    git('-c', 'user.name=t', '-c', 'user.email=t@t', 'commit', '-qm', 'first')
    for path in ('docs/table1.md', 'README.md', 'results/table1/lift/ERLAP-seed0.json'):
        (tmp_path / path).write_text('rendered\n')
    assert not git_commit(tmp_path).endswith('+changes')
    (tmp_path / 'scripts/lib/train.py').write_text('changed\n')
    assert git_commit(tmp_path).endswith('+changes')
