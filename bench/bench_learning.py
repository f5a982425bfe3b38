"""Learning probe: the learner alone on the embedded sim (no ROS, no evolver), evaluated as it trains.

  scripts/bench learning [--task reach] [--library primitives] [--cap L] [--seed 1] [--rl-steps 6000]
                         [--every 1000] [--sac '{"hidden": [128, 128], "batch_size": 128}']
                         [--learner '{"warmup_steps": 200, "algorithm": "td3"}'] [--td3 '{"policy_delay": 2}']

Every ``--every`` RL primitives it prints the recent training success and return, the success and return
of ``--eval`` deterministic episodes on unseen seeds, both temperatures, the type entropy, the mean Q of
the last batch and the share of each primitive type among the last 1,000 primitives. This is the quick
way to see what a hyperparameter does to learning itself, before paying for a full ``scripts/train``.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import deque

import numpy as np
import torch
from erlap_core.cpu import machine_line
from erlap_core.experience import TASK_CAP
from erlap_learner.learner import Learner, LearnerConfig, evaluate
from erlap_learner.sac import SACConfig
from erlap_learner.td3 import TD3Config
from erlap_sim.embedded import EmbeddedEnv
from erlap_sim.primitives import NAMES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--task', default='reach')
    parser.add_argument('--reward-mode', default='dense')
    parser.add_argument('--library', default='primitives', help='primitives | atomic (flat)')
    parser.add_argument('--cap', type=int, default=TASK_CAP,
                        help="cap L on the execution length per episode (default: the task's own)")
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--rl-steps', type=int, default=6000, help='RL primitives')
    parser.add_argument('--every', type=int, default=1000, help='primitives between evaluations')
    parser.add_argument('--eval', type=int, default=20, help='evaluation episodes each time')
    parser.add_argument('--threads', type=int, default=1)
    parser.add_argument('--sac', default='{}', help='SACConfig fields as JSON')
    parser.add_argument('--learner', default='{}', help='LearnerConfig fields as JSON')
    parser.add_argument('--td3', default='{}', help='TD3Config fields as JSON (with learner algorithm td3)')
    args = parser.parse_args()
    print(machine_line(), flush=True)
    torch.set_num_threads(args.threads)

    env = EmbeddedEnv(args.task, args.reward_mode, args.library, max_execution_length=args.cap)
    config = LearnerConfig(**{'seed': args.seed, 'total_rl_steps': args.rl_steps, **json.loads(args.learner)})
    learner = Learner(env.info, config, SACConfig.from_dict(json.loads(args.sac)),
                      td3=TD3Config.from_dict(json.loads(args.td3)))
    types = env.info.space.types
    recent_types: deque[int] = deque(maxlen=1000)
    learner.on_experience = lambda e: recent_types.append(types.index(e.ptype))
    print(f'{args.task} ({args.reward_mode}, {args.library}), L {env.info.max_execution_length}, seed {args.seed}, '
          f'sac {args.sac}, learner {args.learner}, td3 {args.td3}')
    t0, next_report = time.monotonic(), args.every
    while not learner.done():
        learner.run_episode(env)
        if learner.counters.rl_steps < next_report:
            continue
        next_report += args.every
        episodes = evaluate(learner.agent, env, episodes=args.eval)
        u = learner.last_update
        shares = np.bincount(np.asarray(recent_types, int), minlength=len(types)) / max(len(recent_types), 1)
        print(f'steps {learner.counters.rl_steps:6d} | episodes {learner.counters.episodes:5d} | '
              f'train success {learner.recent_success_rate():.2f} return {learner.recent_return():.3f} | '
              f'eval success {np.mean([e.success for e in episodes]):.2f} '
              f'return {np.mean([e.ret for e in episodes]):.3f} | '
              + (f'alpha {u.alpha_type:.3f}/{u.alpha_param:.3f} H_type {u.type_entropy:.2f} Q {u.q_mean:.2f} | '
                 if u else '')
              + ' '.join(f'{NAMES[t]} {s:.2f}' for t, s in zip(types, shares))
              + f' | {time.monotonic() - t0:.0f} s', flush=True)


if __name__ == '__main__':
    main()
