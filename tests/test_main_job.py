"""The main job end to end on the tiny reach task: scripts/train stopped by Ctrl-C, and scripts/compare."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from erlap_nodes import ROOT, load_checkpoint, start_sim, wait_for

SMALL_LEARNER = """\
/**:
  ros__parameters:
    warmup_steps: 100
    learning_starts: 100
    checkpoint_every: 10
    sac:
      hidden: [64, 64]
      batch_size: 64
"""


def small_learner(tmp_path):
    path = tmp_path / 'small_learner.yaml'
    path.write_text(SMALL_LEARNER)
    return str(path)


def episodes_logged(run) -> int:
    try:
        return max(0, len((run / 'episodes.csv').read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


def node_processes_of(run) -> list[str]:
    out = subprocess.run(['pgrep', '-af', str(run)], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if 'pgrep' not in line]


def test_time_to_success_is_the_first_window_at_the_level():
    from results import time_to_success
    # 150 failures, then successes: the last 100 episodes hold 90 successes first at episode 240
    rows = [{'success': str(int(k >= 150)), 'rl_steps': str(10 * (k + 1)), 'evolver_steps': str(8 * (k + 1)),
             'wall_s': str(6.0 * (k + 1))} for k in range(300)]
    reached = time_to_success(rows)
    assert reached['0.9'] == {'episode': 240, 'rl_steps': 2400, 'total_env_steps': 2400 + 1920, 'minutes': 24.0}
    assert reached['0.95']['episode'] == 245
    assert time_to_success(rows[:200]) == {'0.9': None, '0.95': None}


def test_a_run_s_wall_time_counts_parts_killed_before_their_summary():
    from train import run_minutes
    episodes = [{'wall_s': '60.0'}, {'wall_s': '1800.0'}]    # the learner's clock: 30 min over every part
    assert run_minutes(0.0, 600.0, episodes) == 30.0          # an earlier part left no summary
    assert run_minutes(28.0, 180.0, episodes) == 31.0         # it did: its summary plus this part
    assert run_minutes(0.0, 90.0, []) == 1.5


def test_compare_reports_total_steps_and_minutes_over_the_seeds_that_reached():
    from compare import steps_to
    # the counted totals of the learner's and the evolver's env steps; a run older than the count has none
    erlap = [{'reached': {'0.9': {'rl_steps': 10_000, 'total_env_steps': 20_000, 'minutes': 12.0}}},
             {'reached': {'0.9': {'rl_steps': 12_000, 'total_env_steps': 24_000, 'minutes': 14.0}}},
             {'reached': {'0.9': None}}]
    assert steps_to(erlap, '0.9') == '22,000 ± 2,000 steps, 13.0 ± 1.0 min (2/3)'
    assert steps_to(erlap, '0.95') == 'not reached (0/3)'
    older = [{'reached': {'0.9': {'rl_steps': 10_000, 'minutes': 12.0}}}]
    assert steps_to(older, '0.9') == 'not counted (1/1 reached)'


def test_train_ltl_gives_every_node_the_guided_reward_mode(tmp_path):
    from compare import VARIANTS
    from train import parse_args, run_graph
    nodes = run_graph(parse_args(['--task', 'stack', '--reward-mode', 'sparse', *VARIANTS['TRAPs'][0]]), tmp_path)
    assert {n.params['reward_mode'] for n in nodes if 'reward_mode' in n.params} == {'sparse+ltl'}
    assert not any(n.package == 'erlap_evolver' for n in nodes)      # TRAPs: no populations


def test_erlap_imitate_hands_its_weight_to_the_learner_node_alone(tmp_path):
    from compare import VARIANTS
    from train import parse_args, run_graph
    nodes = run_graph(parse_args(['--task', 'cleanup', *VARIANTS['ERLAP-imitate'][0]]), tmp_path)
    learner = [n for n in nodes if n.package == 'erlap_learner']
    assert len(learner) == 1 and learner[0].params['sac.self_imitation'] == 1.0
    assert not any('sac.self_imitation' in n.params for n in nodes if n.package != 'erlap_learner')
    plain = next(n for n in run_graph(parse_args(['--task', 'cleanup']), tmp_path) if n.package == 'erlap_learner')
    assert 'sac.self_imitation' not in plain.params            # the learner's default (0: off) decides


def test_train_hands_the_evolver_options_to_the_evolver_node_alone(tmp_path):
    from train import parse_args, run_graph
    nodes = run_graph(parse_args(['--task', 'reach', '--rank', 'success_first', '--gene-frame', 'world']), tmp_path)
    evolver = [n for n in nodes if n.package == 'erlap_evolver']
    assert len(evolver) == 1 and evolver[0].params['rank'] == 'success_first'
    assert evolver[0].params['gene_frame'] == 'world'
    assert not any('rank' in n.params for n in nodes if n.package != 'erlap_evolver')
    assert not any(n.package == 'erlap_evolver' for n in run_graph(parse_args(['--no-evolver']), tmp_path))
    # without the options the evolver's own params decide (evolver.yaml, or an --evolver-params file)
    for mode in ('dense', 'sparse'):       # the evolver's defaults by reward mode decide rank and kept successes
        evolver = next(n for n in run_graph(parse_args(['--task', 'reach', '--reward-mode', mode]), tmp_path)
                       if n.package == 'erlap_evolver')
        assert not {'rank', 'gene_frame', 'keep_instantiated_successes'} & set(evolver.params)
    evolver = next(n for n in run_graph(parse_args(['--task', 'reach', '--no-keep-instantiated-successes']), tmp_path)
                   if n.package == 'erlap_evolver')
    assert evolver.params['keep_instantiated_successes'] is False


def test_train_stopped_by_ctrl_c_saves_closes_evaluates_and_summarizes(tmp_path):
    run = tmp_path / 'run'
    with open(tmp_path / 'train.log', 'w') as log:
        train = subprocess.Popen([sys.executable, str(ROOT / 'scripts/lib/train.py'), '--task', 'reach',
                                  '--rl-steps', '100000', '--eval-episodes', '5', '--run-dir', str(run),
                                  '--learner-params', small_learner(tmp_path)], stdout=log, stderr=subprocess.STDOUT)
        try:
            wait_for(lambda: episodes_logged(run) >= 40, 240, '40 RL episodes')
            train.send_signal(signal.SIGINT)                   # what Ctrl-C sends
            time.sleep(1.0)                                    # the nodes are stopping: a second stop, as
            train.send_signal(signal.SIGTERM)                  # a kill of the process group adds, is ignored
            assert train.wait(300) == 0, (tmp_path / 'train.log').read_text()[-3000:]
        finally:
            if train.poll() is None:
                train.kill()
    output = (tmp_path / 'train.log').read_text()
    assert 'summary: reach (dense), ERLAP' in output and '(interrupted)' in output
    assert 'evaluation success rate' in output and 'training success (last 100 RL episodes)' in output

    state = load_checkpoint(run)                                # the final checkpoint, written on SIGINT
    counters = state['counters']
    assert counters['updates'] > 0 and counters['episodes'] >= 40
    assert (run / 'bag/metadata.yaml').is_file()               # closed, not left for repair_bag
    audit = json.loads((run / 'bag/audit/summary.json').read_text())
    # every RL transition the learner counted reached the bag; the evolver's ran too
    by_source = audit['by_source']
    assert by_source['rl'] == counters['rl_steps']
    assert by_source.get('p_s', 0) + by_source.get('p_d', 0) > 0
    evaluation = json.loads((run / 'evaluation.json').read_text())
    assert evaluation['episodes'] == 5 and evaluation['rl_steps'] == counters['rl_steps']
    summary = json.loads((run / 'summary.json').read_text())
    assert summary['interrupted'] and set(summary['training_success_reached']) == {'0.9', '0.95'}
    assert not any(summary['restarts'].values()) and summary['restart_events'] == []   # Ctrl-C restarts nothing
    for name in ('config.json', 'learning_curve.png', 'evaluation.csv', 'populations.json', 'logs/learner.log'):
        assert (run / name).is_file(), name
    time.sleep(1.0)
    assert not node_processes_of(run), 'nodes outlived scripts/train'


def test_compare_keeps_finished_runs_resumes_stopped_ones_and_clears_the_rest(tmp_path):
    from compare import finished, prepare

    def run_dir(name, interrupted=None, checkpoint=False):
        run = tmp_path / name
        (run / 'checkpoints').mkdir(parents=True)
        if checkpoint:
            (run / 'checkpoints' / 'learner.pt').write_bytes(b'saved')
        if interrupted is not None:
            (run / 'evaluation.json').write_text('{}')
            (run / 'summary.json').write_text(json.dumps({'interrupted': interrupted}))
        return run

    done = run_dir('done', interrupted=False, checkpoint=True)
    stopped = run_dir('stopped', interrupted=True, checkpoint=True)    # Ctrl-C: evaluated, but not to its end
    killed = run_dir('killed')                                         # died before its first checkpoint
    assert finished(done) and not finished(stopped) and not finished(killed)
    assert prepare(stopped, None) is True and (stopped / 'checkpoints' / 'learner.pt').is_file()
    assert prepare(killed, None) is False and not killed.exists()
    resumed = tmp_path / 'resumed'
    assert prepare(resumed, done) is True                              # --extend: a copy goes on
    assert (resumed / 'checkpoints' / 'learner.pt').read_bytes() == b'saved'
    assert not (resumed / 'evaluation.json').exists() and (done / 'evaluation.json').is_file()


def test_compare_runs_the_variants_at_equal_env_steps_and_reports(tmp_path):
    out = tmp_path / 'compare'
    done = subprocess.run([sys.executable, str(ROOT / 'scripts/lib/compare.py'), '--task', 'reach',
                           '--env-steps', '400', '--seeds', '1', '--variants', 'ERLAP,MAPLE', '--eval-episodes', '5',
                           '--out', str(out), '--learner-params', small_learner(tmp_path)],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    table = (out / 'comparison.md').read_text()
    assert '| ERLAP |' in table and '| MAPLE |' in table
    assert (out / 'curves.png').is_file() and (out / 'proportion.png').is_file()
    erlap, maple = (json.loads((out / f'{name}-seed0/bag/audit/summary.json').read_text())
                    for name in ('ERLAP', 'MAPLE'))
    # equal budgets: ERLAP's learner ran half of the steps, its evolver the rest; MAPLE's learner all of them
    evolved = {name: a['by_source'].get('p_s', 0) + a['by_source'].get('p_d', 0) for name, a in
               (('ERLAP', erlap), ('MAPLE', maple))}
    assert 200 <= erlap['by_source']['rl'] < 300 and evolved['ERLAP'] > 0
    assert maple['by_source']['rl'] >= 400 and evolved['MAPLE'] == 0

    # continued to 600 steps, both runs at once on two domains; the 400-step comparison stays as it was
    longer = tmp_path / 'compare-600'
    done = subprocess.run([sys.executable, str(ROOT / 'scripts/lib/compare.py'), '--task', 'reach',
                           '--env-steps', '600', '--seeds', '1', '--variants', 'ERLAP,MAPLE', '--eval-episodes', '5',
                           '--out', str(longer), '--extend', str(out), '--jobs', '2',
                           '--learner-params', small_learner(tmp_path)],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    domain = int(os.environ['ROS_DOMAIN_ID'])
    assert f'continued to 300 RL steps on ROS domain {domain}' in done.stdout
    assert f'continued to 600 RL steps on ROS domain {domain + 1}' in done.stdout
    from results import read_episodes
    for name, steps in (('ERLAP', 300), ('MAPLE', 600)):
        before, after = (read_episodes(d / f'{name}-seed0') for d in (out, longer))
        assert after[:len(before)] == before and len(after) > len(before)     # the same episodes, then more
        assert int(after[-1]['rl_steps']) >= steps
        assert 'summary:' in (longer / 'logs' / f'{name}-seed0.log').read_text()
    assert json.loads((out / 'MAPLE-seed0/evaluation.json').read_text())['rl_steps'] < 600

    shorter = subprocess.run([sys.executable, str(ROOT / 'scripts/lib/compare.py'), '--task', 'reach', '--env-steps',
                              '400', '--seeds', '1', '--variants', 'MAPLE', '--out', str(tmp_path / 'compare-400'),
                              '--extend', str(longer)], capture_output=True, text=True, timeout=60)
    assert shorter.returncode == 2 and 'not fewer than the 400 of --env-steps 400' in shorter.stderr
    assert not (tmp_path / 'compare-400' / 'MAPLE-seed0').exists()


def test_train_refuses_a_domain_where_another_run_is(launch, tmp_path):
    sim = start_sim(launch, '-r', '__ns:=/sim1')           # what a running scripts/train has on the domain
    wait_for(lambda: 'sim ready' in sim.log(), 60, 'the sim node')
    done = subprocess.run([sys.executable, str(ROOT / 'scripts/lib/train.py'), '--task', 'reach', '--run-dir',
                           str(tmp_path / 'run')], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stdout[-2000:]
    assert 'another ERLAP run is on ROS domain' in done.stderr and '/sim1/sim' in done.stderr
    assert not (tmp_path / 'run').exists()                   # nothing started, nothing written


def test_train_runs_a_task_for_its_budget_in_the_paper_s_tables():
    from compare import VARIANTS
    from render_table import load_grid
    from train import OTHER_TASKS_RL_STEPS, parse_args
    tables = load_grid()
    stack, drawer = tables['table1']['tasks']['stack'][1], tables['table2']['tasks']['put_into_drawer'][1]
    assert parse_args(['--task', 'stack']).rl_steps == stack // 2           # the evolver runs the other half
    assert parse_args(['--task', 'stack', *VARIANTS['MAPLE'][0]]).rl_steps == stack
    assert parse_args(['--task', 'put_into_drawer', '--reward-mode', 'sparse']).rl_steps == drawer // 2
    assert parse_args(['--task', 'stack', '--reward-mode', 'sparse', *VARIANTS['TRAPs'][0]]).rl_steps == \
        tables['table2']['tasks']['stack'][1]                               # sparse+ltl: Table 2's budget
    assert parse_args(['--task', 'reach']).rl_steps == OTHER_TASKS_RL_STEPS   # in neither table
    assert parse_args(['--task', 'put_into_drawer']).rl_steps == OTHER_TASKS_RL_STEPS   # Table 2 runs it sparse
    assert parse_args(['--task', 'stack', '--rl-steps', '7']).rl_steps == 7


def test_every_variant_of_compare_parses_and_has_a_colour_of_its_own():
    from compare import COLORS, VARIANTS
    from train import parse_args
    assert set(COLORS) == set(VARIANTS) and len(set(COLORS.values())) == len(COLORS)
    for options, share in VARIANTS.values():
        parse_args(['--task', 'reach', *options])          # argparse exits on an unknown option or value
        assert 0 < share <= 1
    assert parse_args(['--task', 'reach', *VARIANTS['ERLAP-novelty'][0]]).rank == 'novelty'
    assert parse_args(['--task', 'reach', *VARIANTS['ERLAP-progress'][0]]).rank == 'progress'
    from train import run_graph
    hold = run_graph(parse_args(['--task', 'reach', *VARIANTS['ERLAP-hold'][0]]), ROOT / 'runs' / 'unused')
    assert [n.params.get('hold_temperatures_until_success') for n in hold if n.package == 'erlap_learner'] == [True]
    explore = run_graph(parse_args(['--task', 'reach', *VARIANTS['ERLAP-explore'][0]]), ROOT / 'runs' / 'unused')
    assert [n.params.get('warmup_until_success') for n in explore if n.package == 'erlap_learner'] == [True]
    for variant, evolver in (('ERLAP-progress+kept', ('progress', True)), ('ERLAP-fitness', ('fitness', False)),
                             ('ERLAP-progress', ('progress', False)), ('ERLAP-novelty', ('novelty', False))):
        nodes = run_graph(parse_args(['--task', 'reach', '--reward-mode', 'sparse', *VARIANTS[variant][0]]),
                          ROOT / 'runs' / 'unused')
        assert [(n.params.get('rank'), n.params.get('keep_instantiated_successes'))
                for n in nodes if n.package == 'erlap_evolver'] == [evolver], variant
    for variant, rank in (('ERLAP-progress+kept+bound', 'progress'), ('ERLAP-bound', None)):
        bound = run_graph(parse_args(['--task', 'reach', *VARIANTS[variant][0]]), ROOT / 'runs' / 'u')
        assert [n.params.get('sac.success_lower_bound') for n in bound if n.package == 'erlap_learner'] == [True]
        assert [n.params.get('rank') for n in bound if n.package == 'erlap_evolver'] == [rank], variant
