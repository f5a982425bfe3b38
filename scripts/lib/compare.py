"""scripts/compare: ERLAP against its baselines at equal total environment steps, N seeds each.

Variants (all the same learner, see README): ERLAP (evolver on, object-frame genes, and the evolver's
defaults for the reward mode: P_s ranked by fitness under a dense reward; under a sparse one ties of fitness
broken by progress along the task's LTL formula, and a success of re-instantiated primitives kept as the
sequence it ran), ERLAP-fitness (P_s by fitness and nothing kept, the paper's rule, under either reward),
ERLAP-world (the paper's world-frame genes), ERLAP-success (P_s ranked by success rate first), ERLAP-novelty
and ERLAP-progress (ties of fitness broken by novelty or by progress, nothing kept), ERLAP-progress+kept
(both sparse defaults, also under a dense reward), ERLAP-bound (ERLAP, and the return of a successful
episode bounds its critic targets from below), ERLAP-progress+kept+bound (both sparse defaults and that
bound), MAPLE-like (evolution off), MAPLE+PER (evolution off, half successful / half failed batches),
MAPLE+bound (evolution off, the success lower bound), ERLAP-imitate (ERLAP, and its actors imitate the
primitives of successful episodes that the critic rates above their own), SAC and TD3 (flat, the atomic library), TRAPs
(evolution off, the task's LTL formula progressed in the observation and the reward). ERLAP's learner
gets half of the steps and the evolver the other half (its ``steps_per_rl_step`` is 1), as in the paper.
Every run is a ``scripts/train`` run directory; the comparison reads their evaluation.json and the
audits of their bags, and writes comparison.md (a table like the paper's Tables 1-2), curves.png
(return over total env steps, like Figs. 4/6) and proportion.png (Eq. 8 over steps, like Fig. 7).
A run that has finished is kept; one that was stopped resumes from its checkpoint. ``--extend DIR``
continues a shorter comparison's runs to ``--env-steps``; ``--jobs N`` runs N at a time, on ROS domains of
their own (two runs on one domain would share topics).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from erlap_core.experience import TASK_CAP

from results import RunInUse, read_json, resumes, run_holder

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = {  # name -> (scripts/train options, share of the total steps the learner runs)
    'ERLAP': ([], 0.5),
    'ERLAP-world': (['--gene-frame', 'world'], 0.5),
    'ERLAP-fitness': (['--rank', 'fitness', '--no-keep-instantiated-successes'], 0.5),
    'ERLAP-success': (['--rank', 'success_first'], 0.5),
    'ERLAP-novelty': (['--rank', 'novelty', '--no-keep-instantiated-successes'], 0.5),
    'ERLAP-progress': (['--rank', 'progress', '--no-keep-instantiated-successes'], 0.5),
    'ERLAP-progress+kept': (['--rank', 'progress', '--keep-instantiated-successes'], 0.5),
    'ERLAP-progress+kept+bound': (['--rank', 'progress', '--keep-instantiated-successes', '--success-lower-bound'],
                                  0.5),
    'ERLAP-hold': (['--hold-temperatures'], 0.5),
    'ERLAP-explore': (['--explore-until-success'], 0.5),
    'MAPLE': (['--no-evolver'], 1.0),
    'MAPLE+PER': (['--no-evolver', '--replay-mode', 'per'], 1.0),
    'MAPLE+bound': (['--no-evolver', '--success-lower-bound'], 1.0),
    'SAC': (['--no-evolver', '--library', 'atomic'], 1.0),
    'TD3': (['--no-evolver', '--library', 'atomic', '--algorithm', 'td3'], 1.0),
    'TRAPs': (['--no-evolver', '--ltl'], 1.0),
    'ERLAP-bound': (['--success-lower-bound'], 0.5),
    'ERLAP-imitate': (['--self-imitation', '1.0'], 0.5),
}
MAX_DOMAIN = 101       # the highest ROS_DOMAIN_ID ROS 2 recommends on Linux
# one each; the grids' variants (ERLAP and its levers, the baselines) far apart
COLORS = dict(zip(VARIANTS, ('tab:red', 'tab:pink', 'indianred', 'tab:orange', 'tab:olive', 'tab:cyan', 'black',
                             'darkgoldenrod', 'sienna', 'goldenrod', 'tab:blue', 'tab:green', 'teal', 'tab:gray',
                             'tab:brown', 'tab:purple', 'magenta', 'darkviolet'), strict=True))


def read_csv(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--task', default='lift')
    parser.add_argument('--reward-mode', default='dense')
    parser.add_argument('--env-steps', type=int, default=40000,
                        help='total env steps per run, of the learner and the evolver (default 40000)')
    parser.add_argument('--seeds', type=int, default=3, help='seeds per variant: --first-seed, +1, ...')
    parser.add_argument('--first-seed', type=int, default=0)
    parser.add_argument('--variants', default=','.join(VARIANTS))
    parser.add_argument('--max-length', type=int, default=TASK_CAP,
                        help="cap L on the execution length (default: the task's own)")
    parser.add_argument('--eval-episodes', type=int, default=100)
    parser.add_argument('--learner-params', action='append', default=[], metavar='YAML',
                        help='params file laid over the learner defaults in every run (see scripts/train)')
    parser.add_argument('--jobs', type=int, default=1,
                        help='runs at once, each on a ROS domain of its own: $ROS_DOMAIN_ID, +1, ... (default 1)')
    parser.add_argument('--extend', metavar='DIR',
                        help='continue the runs of an earlier, shorter comparison in DIR to --env-steps (copied into '
                             '--out, resumed) instead of starting them anew')
    parser.add_argument('--out', help='default: runs/compare-<task>-<reward mode>')
    parser.add_argument('--report-only', action='store_true',
                        help='run nothing: the table and plots of the runs already in --out')
    args = parser.parse_args(argv)
    names = args.variants.split(',')
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        parser.error(f'unknown variants {unknown}; choose from {list(VARIANTS)}')
    base_domain = int(os.environ.get('ROS_DOMAIN_ID', '0'))
    if args.jobs < 1 or base_domain + args.jobs - 1 > MAX_DOMAIN:
        parser.error(f'--jobs {args.jobs} from ROS_DOMAIN_ID {base_domain} needs domains up to '
                     f'{base_domain + args.jobs - 1}; ROS 2 allows 0-{MAX_DOMAIN}')
    out = Path(args.out or ROOT / 'runs' / f'compare-{args.task}-{args.reward_mode}')
    out.mkdir(parents=True, exist_ok=True)
    runs = [(name, seed) for seed in range(args.first_seed, args.first_seed + args.seeds) for name in names]
    failed = []
    if not args.report_only:
        todo = [(name, seed) for name, seed in runs if not finished(out / f'{name}-seed{seed}')]
        try:
            earlier = {job: earlier_run(out / f'{job[0]}-seed{job[1]}', job[0], args) for job in todo}
            jobs = [(name, seed, prepare(out / f'{name}-seed{seed}', earlier[name, seed])) for name, seed in todo]
        except (ValueError, RunInUse) as e:
            parser.error(str(e))
        try:
            failed = run_all(jobs, out, args, base_domain)
        except KeyboardInterrupt:
            print('interrupted: the same command continues the unfinished runs', file=sys.stderr)
            return 130
    results: dict[str, list[dict]] = {n: [] for n in names}
    for name, seed in runs:
        run = out / f'{name}-seed{seed}'
        if finished(run):
            summary = read_json(run / 'summary.json')
            results[name].append({'run': run, 'seed': seed,
                                  'reached': summary.get('training_success_reached', {}),
                                  'wall_minutes': summary.get('wall_minutes'),
                                  **json.loads((run / 'evaluation.json').read_text())})
    report(results, out, args)
    if failed:           # the table has the runs that finished; the same command runs the others again
        print(f'failed: {", ".join(f"{name} seed {seed}" for name, seed in failed)} (see their logs)', file=sys.stderr)
    return 1 if failed else 0


def finished(run: Path) -> bool:
    """A run that ended by itself. One stopped by Ctrl-C (it still evaluates) is continued, not reported."""
    summary = read_json(run / 'summary.json')
    return (run / 'evaluation.json').is_file() and bool(summary) and not summary.get('interrupted')


def learner_steps(name: str, args) -> int:
    """The learner's share of the total env steps (ERLAP's evolver runs the rest)."""
    return int(args.env_steps * VARIANTS[name][1])


def earlier_run(run: Path, name: str, args) -> Path | None:
    """The finished run of the --extend comparison that ``run`` continues, if any; ValueError if it is
    another task or not shorter."""
    earlier = Path(args.extend) / run.name if args.extend else None
    if earlier is None or not finished(earlier) or resumes(run):
        return None
    config = read_json(earlier / 'config.json')
    if (config.get('task'), config.get('reward_mode')) != (args.task, args.reward_mode):
        raise ValueError(f"--extend: {earlier} is {config.get('task')} ({config.get('reward_mode')}), "
                         f'not {args.task} ({args.reward_mode})')
    steps = learner_steps(name, args)
    ran = config.get('rl_steps', config.get('steps', 0))        # older runs: steps
    if ran >= steps:
        raise ValueError(f'--extend: {earlier} already ran {ran} RL steps, '
                         f'not fewer than the {steps} of --env-steps {args.env_steps}')
    return earlier


def prepare(run: Path, earlier: Path | None) -> bool:
    """Get ``run`` ready to start; True if it resumes. A run stopped with a checkpoint resumes; a run of
    --extend is copied in and resumes; anything else left in ``run`` (a run killed before its first
    checkpoint) is removed and the run starts anew. A run another process runs now is left alone: RunInUse."""
    if (holder := run_holder(run)) is not None:
        raise RunInUse(run, holder)
    if resumes(run):
        return True
    shutil.rmtree(run, ignore_errors=True)
    if earlier is None:
        return False
    shutil.copytree(earlier, run, symlinks=True)
    (run / 'evaluation.json').unlink()      # written again when the continued run ends; summary.json adds to its time
    return True


def run_all(jobs: list[tuple[str, int, bool]], out: Path, args, base_domain: int) -> list[tuple[str, int]]:
    """Run the ``(variant, seed, resume)`` jobs, ``args.jobs`` at a time, each on a ROS domain of its own,
    and return the (variant, seed) of those that failed. With one at a time a run's output is shown; with
    more, it goes to <out>/logs/<run>.log."""
    free = list(range(base_domain, base_domain + args.jobs))
    running: dict[subprocess.Popen, tuple[str, int, int]] = {}
    failed = []
    try:
        while jobs or running:
            while jobs and free:
                (name, seed, resume), domain = jobs.pop(0), free.pop(0)
                running[start_run(out / f'{name}-seed{seed}', name, seed, resume, domain, args)] = (name, seed, domain)
            time.sleep(1.0)
            for proc, (name, seed, domain) in list(running.items()):
                if proc.poll() is not None:
                    del running[proc]
                    free.append(domain)
                    ok = proc.returncode == 0
                    print(f"== {name}, seed {seed}: {'finished' if ok else f'failed (exit {proc.returncode})'}",
                          file=sys.stdout if ok else sys.stderr, flush=True)
                    if not ok:
                        failed.append((name, seed))
        return failed
    except KeyboardInterrupt:      # the runs got the same Ctrl-C: each saves its state, evaluates and ends
        print('stopping: waiting for the runs to save their state', flush=True)
        for proc in running:
            proc.wait()
        raise


def start_run(run: Path, name: str, seed: int, resume: bool, domain: int, args) -> subprocess.Popen:
    """``scripts/train`` for one run, on ROS domain ``domain``."""
    steps = learner_steps(name, args)
    command = [sys.executable, str(ROOT / 'scripts/lib/train.py'), '--task', args.task,
               '--reward-mode', args.reward_mode, '--rl-steps', str(steps), '--seed', str(seed),
               '--max-length', str(args.max_length), '--eval-episodes', str(args.eval_episodes), '--run-dir', str(run),
               *(a for path in args.learner_params for a in ('--learner-params', path)),
               *(['--resume'] if resume else []), *VARIANTS[name][0]]
    log = run.parent / 'logs' / f'{run.name}.log' if args.jobs > 1 else None
    print(f"== {name}, seed {seed}: {'continued to ' if resume else ''}{steps} RL steps on ROS domain "
          f"{domain}{f', output in {log}' if log else ''}", flush=True)
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain)}
    if log is None:
        return subprocess.Popen(command, env=env)
    log.parent.mkdir(exist_ok=True)
    with open(log, 'a') as sink:          # the child holds its own descriptor of the log
        return subprocess.Popen(command, env=env, stdout=sink, stderr=subprocess.STDOUT)


def total_steps(point: dict) -> int | None:
    """Total env steps at a success level, as counted in episodes.csv (None: a run older than the count)."""
    return point.get('total_env_steps')


def steps_to(runs: list[dict], level: str) -> str:
    """Total env steps and wall-clock minutes at which the runs' training success first reached ``level``:
    mean ± std over the seeds that reached it, and how many did."""
    reached = [r['reached'][level] for r in runs if r['reached'].get(level)]
    if not reached:
        return f'not reached (0/{len(runs)})'
    if any(total_steps(point) is None for point in reached):
        return f'not counted ({len(reached)}/{len(runs)} reached)'
    steps = np.array([total_steps(point) for point in reached])
    minutes = np.array([point['minutes'] for point in reached])
    return (f'{steps.mean():,.0f} ± {steps.std():,.0f} steps, {minutes.mean():.1f} ± {minutes.std():.1f} min '
            f'({len(reached)}/{len(runs)})')


def report(results: dict[str, list[dict]], out: Path, args) -> None:
    """comparison.md (the table), curves.png (return over total env steps) and proportion.png (Eq. 8)."""
    lines = table(results, args)
    (out / 'comparison.md').write_text('\n'.join(lines) + '\n')
    print('\n'.join(lines))
    plots(results, out, args)
    print(f'-> {out}/comparison.md, curves.png, proportion.png')


def table(results: dict[str, list[dict]], args) -> list[str]:
    lines = [f'# {args.task} ({args.reward_mode}): {args.env_steps} total env steps per run, '
             f'{args.eval_episodes} evaluation episodes', '',
             '| algorithm | success % (mean ± std) | seeds | return (mean) | total env steps to 90 % | to 95 % |',
             '|---|---|---|---|---|---|']
    for name, runs in results.items():
        if runs:
            s = np.array([100 * r['success_rate'] for r in runs])
            ret = np.mean([r['return_mean'] for r in runs])
            lines.append(f'| {name} | {s.mean():.1f} ± {s.std():.1f} | {len(runs)} | {ret:.3f} | '
                         f'{steps_to(runs, "0.9")} | {steps_to(runs, "0.95")} |')
    lines += ['', 'To a level: the first point where the last 100 RL (training, stochastic) episodes reached it, '
              "in total env steps (the learner's and the evolver's, counted in episodes.csv) and wall-clock "
              'minutes from the start of the run, mean ± std over the seeds that reached it.', '',
              '| algorithm | seed | evaluation | return | to 90 % | successful transitions in D (rl / p_s / p_d) '
              '| RL successes; their re-runs that succeeded | run |', '|---|---|---|---|---|---|---|---|']
    for name, runs in results.items():
        for r in runs:
            point = r['reached'].get('0.9')
            to90 = (f"{total_steps(point):,} steps, {point['minutes']:.1f} min" if point and total_steps(point)
                    else 'not counted' if point else '—')
            audit = read_json(Path(r['run']) / 'bag' / 'audit' / 'summary.json')
            ok = audit.get('successful_by_source', {})
            wall = f"{r['wall_minutes']:.1f} min" if r['wall_minutes'] is not None else '?'
            kept = (f"{audit['rl_successes']}; {audit['rl_success_rerun_successes']} of {audit['rl_success_reruns']}"
                    if 'rl_successes' in audit else '?')     # audits before the successes table: '?'
            lines.append(f"| {name} | {r['seed']} | {100 * r['success_rate']:.0f} % | {r['return_mean']:.3f} | "
                         f"{to90} | {ok.get('rl', 0)} / {ok.get('p_s', 0)} / {ok.get('p_d', 0)} of "
                         f"{audit.get('transitions', '?')} | {kept} | {wall} |")
    return lines


def mean_curve(curves: list[tuple[np.ndarray, np.ndarray]], grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean ± std over runs of each run's trailing mean, where every run has data (where one stopped early,
    a mean over the rest would jump)."""
    ys = []
    for x, y in curves:
        w = max(1, min(50, len(y) // 5))
        smooth = np.convolve(y, np.ones(w) / w, 'valid')    # trailing mean: no drop at the edges
        ys.append(np.interp(grid, x[w - 1:], smooth, left=np.nan, right=np.nan))
    ys = np.array(ys)
    covered = np.isfinite(ys).all(0)
    mean, std = np.full(len(grid), np.nan), np.full(len(grid), np.nan)
    mean[covered], std[covered] = ys[:, covered].mean(0), ys[:, covered].std(0)
    return mean, std


def audit_series(run: Path, name: str, column: str) -> tuple[np.ndarray, np.ndarray] | None:
    rows = read_csv(run / 'bag' / 'audit' / name)
    if not rows:
        return None
    return np.array([int(x['transitions']) for x in rows]), np.array([float(x[column]) for x in rows])


def plots(results: dict[str, list[dict]], out: Path, args) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    fig2, ax2 = plt.subplots(figsize=(7, 4))
    grid = np.linspace(0, args.env_steps, 50)
    for name, runs in results.items():
        color = COLORS[name]
        curves = [c for r in runs if (c := audit_series(Path(r['run']), 'fitness.csv', 'fitness'))]
        if curves:
            mean, std = mean_curve(curves, grid)
            ax.plot(grid, mean, color=color, label=name)
            ax.fill_between(grid, mean - std, mean + std, color=color, alpha=0.2)
        for k, r in enumerate(runs):
            series = audit_series(Path(r['run']), 'proportion.csv', 'proportion')
            if series:
                ax2.plot(*series, color=color, alpha=0.8, label=name if k == 0 else None)
    ax.set_xlabel('total environment steps (primitives, all sources)')
    ax.set_ylabel('RL episode return')
    ax.set_title(f'{args.task} ({args.reward_mode}): mean ± std over seeds')
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / 'curves.png', dpi=110)
    ax2.set_xlabel('transitions in the replay buffer')
    ax2.set_ylabel('successful / failed experience (Eq. 8)')
    ax2.set_title('experience distribution of the replay buffer')
    ax2.legend()
    fig2.tight_layout()
    fig2.savefig(out / 'proportion.png', dpi=110)
    plt.close('all')


if __name__ == '__main__':
    sys.exit(main())
