"""Evaluate a checkpoint: N episodes of the deterministic policy (argmax type, mean parameters).

    python -m erlap_learner.evaluate runs/x/checkpoints/learner.pt --episodes 100 --out runs/x
writes evaluation.json (success rate, returns, how the failed episodes ended and how far along the task's
formula) and evaluation.csv (one row per episode); ``--trace`` adds evaluation_trace.csv (one row per
primitive, with the positions after it) and prints what the misses are made of (``erlap_learner.misses``).
Episodes run on seeds unseen in training (from 1,000,000 on), in the embedded MuJoCo core by default, or
through any node that serves the sim's interfaces (``--driver /my_arm``: a sim node or a real arm's driver).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import Counter
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from .learner import ENDINGS, evaluate, load_agent
from .misses import report as misses_report


def summarize(episodes, meta: dict) -> dict:
    returns = np.array([e.ret for e in episodes])
    return {'task': meta['task'], 'reward_mode': meta['reward_mode'], 'library': meta['library'],
            'episodes': len(episodes), 'success_rate': float(np.mean([e.success for e in episodes])),
            'return_mean': float(returns.mean()), 'return_std': float(returns.std()),
            'primitives_mean': float(np.mean([e.primitives for e in episodes])),
            'failed': failed(episodes)}


def failed(episodes) -> dict:
    """What the failed episodes are made of: how each ended (an object lost, the cap L, the executor), the
    quartiles of their returns, where a dense reward's stage shows how far they got, and how many ended at
    each share of the task's formula met, which names the stage under any reward."""
    missed = [e for e in episodes if not e.success]
    ended = {how: sum(e.ended == how for e in missed) for how in ENDINGS if how != 'goal'}
    quartiles = np.quantile([e.ret for e in missed], (0.25, 0.5, 0.75)).round(3).tolist() if missed else []
    shares = Counter(f'{e.progress:.2f}' for e in missed)
    return {'episodes': len(missed), 'ended': ended, 'return_quartiles': quartiles,
            'primitives_mean': float(np.mean([e.primitives for e in missed])) if missed else None,
            'progress': dict(sorted(shares.items()))}


class Trace:
    """evaluation_trace.csv (``--trace``): a row for each episode's first state and one per primitive it ran,
    with the reward, the formula's share met and the world positions the observation names (``*_pos``: the
    gripper's, each object's, each goal place's) after it. Where a miss went wrong, from what the policy saw."""

    def __init__(self, path: Path, spec):
        self.fields = [(f.name, f.start) for f in spec.observation_layout if f.name.endswith('_pos') and f.size == 3]
        self.names = {p.type: p.name for p in spec.primitives}
        self.file = open(path, 'w', newline='')
        self.writer = csv.writer(self.file)
        self.writer.writerow(['seed', 'primitive', 'type', 'reward', 'success', 'progress',
                              *(f'{name}_{axis}' for name, _ in self.fields for axis in 'xyz')])
        self.k = 0

    def start(self, seed: int, obs) -> None:
        self.k = 0
        self.row(seed, '', '', '', '', obs)

    def step(self, seed: int, ptype: int, out) -> None:
        self.k += 1
        self.row(seed, self.names.get(ptype, ptype), f'{out.reward:.4f}', int(out.success), f'{out.progress:.3f}',
                 out.observation)

    def close(self) -> None:
        self.file.close()

    def row(self, seed, ptype, reward, success, progress, obs) -> None:
        where = [f'{x:.4f}' for _, start in self.fields for x in obs[start:start + 3]]
        self.writer.writerow([seed, self.k, ptype, reward, success, progress, *where])


@contextmanager
def open_env(args, meta: dict, info):
    """The embedded core, or a client of the driver at ``args.driver`` on a node of its own."""
    if not args.driver:
        from erlap_sim.embedded import EmbeddedEnv
        yield EmbeddedEnv(meta['task'], meta['reward_mode'], info.library, info.max_execution_length)
        return
    import rclpy
    from erlap_core.sim_client import SimClient
    from rclpy.executors import SingleThreadedExecutor
    rclpy.init()
    node = rclpy.create_node('evaluate')
    executor = SingleThreadedExecutor()        # the client spins it while it waits (the node holds it weakly)
    executor.add_node(node)
    try:
        client = SimClient(node, args.session, meta['task'], meta['reward_mode'], info.library, args.driver,
                           args.timeout, args.interface, spin_here=True)
        if not client.wait_for_sim(args.timeout):
            raise ConnectionError(f'no driver serves reset_episode and step_primitive under {args.driver!r} '
                                  f'(waited {args.timeout:g} s)')
        yield client
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('checkpoint')
    parser.add_argument('--episodes', type=int, default=100)
    parser.add_argument('--first-seed', type=int, default=1_000_000)
    parser.add_argument('--task', help='evaluate on another task with the same spaces (default: the trained one)')
    parser.add_argument('--reward-mode', help='dense | sparse (default: the trained one)')
    parser.add_argument('--out', help='directory for evaluation.json and evaluation.csv (default: beside the run)')
    parser.add_argument('--driver', metavar='NAMESPACE',
                        help='run the episodes through the node serving reset_episode and step_primitive there '
                             '(default: the embedded MuJoCo core)')
    parser.add_argument('--session', default='evaluate', help="the driver's session (with --driver)")
    parser.add_argument('--interface', default='service', help='service | action (with --driver)')
    parser.add_argument('--timeout', type=float, default=30.0, help='s to wait for the driver (with --driver)')
    parser.add_argument('--trace', action='store_true',
                        help='also write evaluation_trace.csv: every primitive, with the positions after it')
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    state, agent, info = load_agent(args.checkpoint, 'evaluate')
    meta = dict(state['meta'], task=args.task or info.task, reward_mode=args.reward_mode or info.reward_mode)
    out = Path(args.out) if args.out else Path(args.checkpoint).resolve().parent.parent
    out.mkdir(parents=True, exist_ok=True)
    trace = None
    try:
        with open_env(args, meta, info) as env:
            env.reset(args.first_seed)
            if env.info.space != info.space or env.info.obs_dim != info.obs_dim:
                print(f'evaluate: task {meta["task"]} has other spaces than the checkpoint', file=sys.stderr)
                return 1
            trace = Trace(out / 'evaluation_trace.csv', env.spec) if args.trace else None
            episodes = evaluate(agent, env, args.episodes, args.first_seed, trace=trace)
    except ConnectionError as err:
        print(f'evaluate: {err}', file=sys.stderr)
        return 1
    finally:
        if trace is not None:
            trace.close()
    summary = summarize(episodes, meta)
    summary['checkpoint'] = str(args.checkpoint)
    summary['driver'] = args.driver or 'embedded'
    counters = state['counters']
    summary['rl_steps'] = counters.get('rl_steps', counters.get('env_steps'))   # older checkpoints: env_steps
    (out / 'evaluation.json').write_text(json.dumps(summary, indent=2) + '\n')
    with open(out / 'evaluation.csv', 'w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=list(asdict(episodes[0])))
        writer.writeheader()
        writer.writerows(asdict(e) for e in episodes)
    misses = summary['failed']
    ended = ', '.join(f'{n} {how}' for how, n in misses['ended'].items() if n)
    print(f'{meta["task"]} ({meta["reward_mode"]}): success {100 * summary["success_rate"]:.1f}% over '
          f'{len(episodes)} episodes, return {summary["return_mean"]:.3f} ± {summary["return_std"]:.3f}'
          + (f'; {misses["episodes"]} failed ({ended})' if misses['episodes'] else '')
          + f' -> {out / "evaluation.json"}')
    if args.trace:
        print('\n'.join(misses_report(out)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
