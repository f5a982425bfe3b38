"""The grid's plan: each cell's wall time from the rates of this CPU's records, and what a stopped cell holds."""

import cell_record
import estimate
import pytest
import render_table


def test_the_plan_estimates_each_cell_from_the_rates_of_this_cpu_s_records(tmp_path):
    amd = {'model': 'AMD EPYC', 'flags': ['avx2', 'fma']}

    def record(task, variant, seed, steps, minutes, cpu=amd):
        cell_record.write_record(tmp_path / 'results' / 'table1' / task / f'{variant}-seed{seed}.json',
                          {'variant': variant, 'env_steps': {'total': steps}, 'wall_minutes': minutes, 'cpu': cpu})
    record('lift', 'ERLAP', 0, 20_000, 20.0)
    record('stack', 'ERLAP', 0, 60_000, 100.0)          # ERLAP: 80,000 env steps in 120 min
    record('lift', 'SAC', 0, 20_000, 10.0)
    record('lift', 'MAPLE', 0, 20_000, 1.0, cpu={'model': 'Intel Xeon', 'flags': ['avx2']})  # another CPU's
    record('lift', 'MAPLE', 1, 20_000, 2.0, cpu={**amd, 'flags': ['avx2', 'fma', 'avx512_bf16']})  # its model's
    cell_record.write_record(tmp_path / 'results' / 'table1' / 'lift' / 'superseded' / 'MAPLE-seed2.json',
                      {'variant': 'MAPLE', 'env_steps': {'total': 20_000}, 'wall_minutes': 1.0,
                       'cpu': amd})                                   # set aside: not counted
    known, basis = estimate.rates(tmp_path, amd)
    assert known == {'ERLAP': pytest.approx(80_000 / 120), 'SAC': 2_000}
    assert basis == "this CPU's records"
    elsewhere, basis = estimate.rates(tmp_path, {'model': 'AMD EPYC', 'flags': ['avx2']})   # a CPU with none
    assert elsewhere['MAPLE'] == pytest.approx(40_000 / 3) and elsewhere['SAC'] == 2_000
    assert basis.startswith('the records of other CPUs')
    bf16 = {**amd, 'flags': ['avx2', 'fma', 'avx512_bf16']}        # MAPLE only: SAC's rate is borrowed
    borrowed, basis = estimate.rates(tmp_path, bf16)
    assert borrowed == {'MAPLE': 10_000, 'SAC': 2_000} and basis == "this CPU's records (SAC: other CPUs')"
    zen5 = {**bf16, 'generation': 'family 26 model 2'}             # records before generations were named
    unnamed, basis = estimate.rates(tmp_path, zen5)
    assert unnamed == borrowed and basis.startswith("the records of this CPU's model name and flags")
    record('lift', 'MAPLE', 5, 20_000, 0.5, cpu={**bf16, 'generation': 'family 25 model 17'})   # another one's
    assert estimate.rates(tmp_path, zen5)[0]['MAPLE'] == 10_000
    record('lift', 'MAPLE', 6, 20_000, 4.0, cpu=zen5)               # its own, once it has one
    assert estimate.rates(tmp_path, zen5) == ({'MAPLE': 5_000, 'SAC': 2_000}, "this CPU's records (SAC: other CPUs')")
    assert estimate.estimate_minutes('ERLAP', 40_000, known) == pytest.approx(60)
    assert estimate.estimate_minutes('MAPLE', 40_000, known) == pytest.approx(60)     # the primitives library's rate
    assert estimate.estimate_minutes('TD3', 40_000, known) == pytest.approx(20)       # the flat one's
    assert estimate.estimate_minutes('TD3', 40_000, {'ERLAP': 500.0}) is None
    tables = render_table.load_grid()
    spec = tables['table1']
    lines = estimate.plan(tables, [('table1', 'lift', 'MAPLE', 3), ('table2', 'stack', 'TD3', 0)],
                          {'ERLAP': 1_000.0}, jobs=2)
    assert lines[0] == f'  table1 lift MAPLE seed 3: {spec["tasks"]["lift"][1]:,} env steps, ~20 min'
    assert lines[1] == f'  table2 stack TD3 seed 0: {tables["table2"]["tasks"]["stack"][1]:,} env steps'
    assert lines[2].startswith('about 0.3 h of runs, 0.2 h at 2 at once')
    assert lines[2].endswith('; 1 of the cells with no rate yet')
    half = spec['tasks']['lift'][1] // 2                 # a stopped cell: its estimate covers only the rest
    cell = ('table1', 'lift', 'MAPLE', 3)
    lines = estimate.plan(tables, [cell], {'ERLAP': 1_000.0}, jobs=1, started={cell: half})
    assert lines[0] == (f'  table1 lift MAPLE seed 3: {spec["tasks"]["lift"][1]:,} env steps (resumes at {half:,}), '
                        '~10 min')


def test_a_stopped_cell_holds_the_env_steps_of_its_last_episode_once_it_has_a_checkpoint(tmp_path):
    run = tmp_path / 'run'
    (run / 'checkpoints').mkdir(parents=True)
    (run / 'episodes.csv').write_text('episode,rl_steps,evolver_steps,success,return\n'
                                      '0,100,40,0,0.1\n1,220,90,1,1.0\n')
    assert estimate.resumed_steps(run) == 0                  # no checkpoint: the run starts afresh
    (run / 'checkpoints' / 'learner.pt').write_bytes(b'')
    assert estimate.resumed_steps(run) == 310
    assert estimate.resumed_steps(tmp_path / 'absent') == 0
