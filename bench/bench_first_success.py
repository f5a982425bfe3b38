"""Before the first success under a sparse reward: how soon each kind of exploration finds one.

  scripts/bench first_success [--tasks lift,put_into_drawer] [--seeds 4] [--first-seed 0] [--env-steps 10000]
                              [--variants random,fitness,novelty,progress] [--out runs/bench-first-success]
  scripts/bench first_success --merge DIR [DIR ...] --out DIR    (earlier runs' results in one table and plot)

Under a sparse reward every reward is 0 until a first success, so the learner's critic has nothing to learn
and SAC's policy follows its entropy term alone: its primitives are close to uniformly random (its first
``warmup_steps`` are exactly that). This bench puts a uniformly random stand-in where the learner is, on the
embedded MuJoCo core (no ROS, no networks), with the evolver's own loop (``erlap_evolver.evolver.Evolver``)
beside it, and counts total env steps (every source's primitives) until the first successful episode:
  random          evolution off (MAPLE): the stand-in takes every env step
  fitness         ERLAP as the paper ranks P_s: the stand-in takes half of the env steps, the evolver half
  novelty         the same, P_s ranking ties of fitness by novelty (at fitness 0, every individual ties)
  success_first   the same, P_s ranked by success rate first
  progress        the same, P_s ranking ties of fitness by progress along the task's LTL formula
  <rank>+kept     that rank with keep_instantiated_successes: an execution of re-instantiated genes that
                  reached the goal joins P_s as the sequence it ran
It also counts the successful episodes within the budget: a first success that the populations carry
multiplies. Re-instantiated primitives get uniformly random parameters, as the stand-in's would be. The
figure holds until the learner's first success only: after it, the learner learns, which this bench
leaves out. Writes <out>/first_success.json and <out>/first_success.png (successes over env steps).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from erlap_core.cpu import machine_line
from erlap_core.experience import roll_out
from erlap_evolver.config import RANKS, EvolverConfig
from erlap_evolver.evolver import Evolver
from erlap_evolver.frames import SceneFrames
from erlap_evolver.operators import Library
from erlap_evolver.population import Populations
from erlap_sim.embedded import EmbeddedEnv

KEPT = '+kept'
VARIANTS = ('random', *RANKS, *(rank + KEPT for rank in RANKS))
EVOLVER_SEED_OFFSET = 1_000_003       # the evolver's placements, apart from the stand-in learner's


def random_choice(env: EmbeddedEnv, rng: np.random.Generator):
    """The stand-in learner: a uniformly random type and parameters, the primitive that would cross the cap
    L dropped (as the learner does)."""
    space = env.info.space

    def choose(_obs, length):
        k = int(rng.integers(space.n_types))
        if length + env.info.length(space.types[k]) > env.info.max_execution_length:
            return None
        return space.types[k], rng.uniform(-1, 1, space.param_dims[k]).astype(np.float32)
    return choose


class Watched:
    """An EmbeddedEnv that keeps the furthest progress along the task's formula its episodes reached."""

    def __init__(self, env: EmbeddedEnv):
        self.env, self.furthest = env, 0.0

    def __getattr__(self, name):
        return getattr(self.env, name)

    def step(self, ptype, params, while_waiting=None):
        out = self.env.step(ptype, params, while_waiting)
        self.furthest = max(self.furthest, out.progress)
        return out


def make_evolver(env: Watched, variant: str, seed: int, emit) -> Evolver:
    info = env.info
    rank, kept = variant.removesuffix(KEPT), variant.endswith(KEPT)
    library = Library.from_info(info)
    rng = np.random.default_rng(seed + 1)

    def instantiate(_state, ptype):
        return rng.uniform(-1, 1, info.space.param_dims[info.space.types.index(ptype)]).astype(np.float32)
    config = EvolverConfig(rank=rank, seed=seed, keep_instantiated_successes=kept)
    return Evolver(Populations(library, config), env, SceneFrames(env.spec),
                   instantiate, emit, rng)


def run(task: str, variant: str, seed: int, budget: int) -> dict:
    """One stand-in run: total env steps at each successful episode, and the source of the first."""
    learner_env, evolver_env = EmbeddedEnv(task, 'sparse'), EmbeddedEnv(task, 'sparse')
    evolver_env.next_seed = EVOLVER_SEED_OFFSET * (seed + 1)
    learner_env.next_seed = seed * EVOLVER_SEED_OFFSET
    learner_env, evolver_env = Watched(learner_env), Watched(evolver_env)
    rng, steps, successes = np.random.default_rng(seed), [0], []

    def count(e) -> None:
        steps[0] += 1
        if e.success:
            successes.append((steps[0], e.source))
    evolver = None if variant == 'random' else make_evolver(evolver_env, variant, seed, count)
    episodes = 0
    while steps[0] < budget:
        record = roll_out(learner_env, random_choice(learner_env, rng), count, f'rl-{episodes}', -1)
        episodes += 1
        if evolver is not None:
            evolver.offer(record)
            while steps[0] < budget and evolver.step():
                pass
    first = successes[0] if successes else None
    return {'task': task, 'variant': variant, 'seed': seed, 'env_steps': steps[0], 'rl_episodes': episodes,
            'first_success': first and first[0], 'first_source': first and first[1],
            'furthest': {'rl': learner_env.furthest, 'evolver': evolver_env.furthest if evolver else None},
            'successes': [s for s, _ in successes], 'by_source': {src: sum(1 for _, s in successes if s == src)
                                                               for src in ('rl', 'p_s', 'p_d')},
            'instantiated_kept': evolver.populations.instantiated_kept if evolver else 0}


def mean_furthest(rows: list[dict], side: str) -> str:
    """The mean over seeds of how far along the formula one side got ('—' without an evolver, or for runs
    made before the bench kept it)."""
    values = [r.get('furthest', {}).get(side) for r in rows]
    return '—' if None in values else f'{np.mean(values):.2f}'


def summary_line(rows: list[dict]) -> str:
    found = [r['first_success'] for r in rows if r['first_success']]
    counts = [len(r['successes']) for r in rows]
    first = f'{np.mean(found):,.0f} ± {np.std(found):,.0f}' if found else '—'
    furthest = ' / '.join(mean_furthest(rows, side) for side in ('rl', 'evolver'))
    return (f'| {rows[0]["task"]} | {rows[0]["variant"]} | {len(found)} / {len(rows)} | {first} | '
            f'{" / ".join(str(r["first_success"] or "—") for r in rows)} | {np.mean(counts):.1f} | '
            f'{" / ".join(r["first_source"] or "—" for r in rows)} | {furthest} |')


def plot(results: list[dict], out: Path, budget: int) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    tasks = sorted({r['task'] for r in results})
    fig, axes = plt.subplots(1, len(tasks), figsize=(5.5 * len(tasks), 4), squeeze=False)
    grid = np.linspace(0, budget, 101)
    for ax, task in zip(axes[0], tasks):
        for variant in VARIANTS:
            rows = [r for r in results if r['task'] == task and r['variant'] == variant]
            if rows:
                mean = np.mean([np.searchsorted(r['successes'], grid, side='right') for r in rows], axis=0)
                ax.plot(grid, mean, label=f'{variant} ({len(rows)} seeds)')
        ax.set(title=f'{task} (sparse)', xlabel='total env steps', ylabel='successful episodes (mean over seeds)')
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / 'first_success.png', dpi=110)


def report(results: list[dict], out: Path, budget: int) -> None:
    """The summary table, one row per task and variant, and the plot."""
    print('| task | variant | runs with a success | first success, env steps (mean ± std of those) | per seed | '
          'successful episodes | source of the first | furthest progress (stand-in / evolver) |')
    print('|---' * 8 + '|')
    for task in dict.fromkeys(r['task'] for r in results):
        for variant in dict.fromkeys(r['variant'] for r in results if r['task'] == task):
            print(summary_line(sorted((r for r in results if r['task'] == task and r['variant'] == variant),
                                      key=lambda r: r['seed'])))
    plot(results, out, budget)
    print(f'\n{out / "first_success.png"}')


def merge(dirs: list[Path], out: Path, budget: int) -> None:
    results = [r for d in dirs for r in json.loads((d / 'first_success.json').read_text())]
    out.mkdir(parents=True, exist_ok=True)
    (out / 'first_success.json').write_text(json.dumps(results, indent=1) + '\n')
    seeds = sorted({r['seed'] for r in results})
    print(f'sparse reward, {budget:,} total env steps per run, seeds {seeds[0]}-{seeds[-1]}, from {len(dirs)} runs\n')
    report(results, out, budget)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--tasks', default='lift,put_into_drawer')
    parser.add_argument('--variants', default='random,fitness,novelty,progress')
    parser.add_argument('--seeds', type=int, default=4)
    parser.add_argument('--first-seed', type=int, default=0, help='seeds first-seed, +1, ... (to add seeds to a run)')
    parser.add_argument('--env-steps', type=int, default=10_000, help='total env steps per run')
    parser.add_argument('--out', default='runs/bench-first-success')
    parser.add_argument('--merge', nargs='+', metavar='DIR',
                        help='run nothing: tabulate and plot the first_success.json of earlier runs together')
    args = parser.parse_args()
    if args.merge:
        merge([Path(d) for d in args.merge], Path(args.out), args.env_steps)
        return
    variants = args.variants.split(',')
    unknown = sorted(set(variants) - set(VARIANTS))
    if unknown:
        parser.error(f'unknown variants {unknown}; known: {list(VARIANTS)}')
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(machine_line(), flush=True)
    results = []
    for task in args.tasks.split(','):
        for variant in variants:
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                t0 = time.monotonic()
                results.append(run(task, variant, seed, args.env_steps))
                r = results[-1]
                print(f'  {task} {variant} seed {seed}: first success at {r["first_success"] or "—"} env steps '
                      f'({r["first_source"] or "none"}), {len(r["successes"])} in {r["env_steps"]:,}, furthest '
                      f'progress {r["furthest"]}, by source {r["by_source"]}, kept {r["instantiated_kept"]} '
                      f'[{time.monotonic() - t0:.0f} s]', flush=True)
                (out / 'first_success.json').write_text(json.dumps(results, indent=1) + '\n')
    print(f'\nsparse reward, {args.env_steps:,} total env steps per run, seeds {args.first_seed}-'
          f'{args.first_seed + args.seeds - 1}\n')
    report(results, out, args.env_steps)


if __name__ == '__main__':
    main()
