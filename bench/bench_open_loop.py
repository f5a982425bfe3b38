"""What a perfect individual can score: a solving primitive sequence, replayed open loop on fresh placements.

  scripts/bench_open_loop [--tasks lift,stack,pick_place] [--sources 20] [--placements 25]

An individual in P_s / P_d is a fixed sequence of primitives with absolute parameters, and the evolver
executes it on a fresh placement each time (``placement: fresh``), so its fitness is the average over
placements. For each task this takes the scripted oracle's executed sequence on ``--sources`` placements
where the oracle succeeded and replays each, unchanged, on ``--placements`` other placements (seeds no
source uses). The success rate of those replays bounds how often even the best possible individual can
put successful experience into D on that task; the oracle's own (closed-loop) rate is printed beside it.
No ROS: the embedded MuJoCo environment only.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from erlap_sim.env import PrimitiveEnv
from erlap_sim.oracle import run_episode
from erlap_sim.tasks import TASKS

FRESH_SEED0 = 1_000_000     # replay placements: far from the source seeds 0, 1, ...


def replay_rates(task: str, sources: int, placements: int) -> tuple[float, np.ndarray, int]:
    """(oracle success rate over the source seeds tried, per-source open-loop success rates, primitives run)."""
    env = PrimitiveEnv(task=task, reward_mode='dense' if TASKS[task].dense else 'sparse')
    sequences, tried = [], 0
    while len(sequences) < sources:
        success, _, actions = run_episode(env, tried)
        tried += 1
        if success:
            sequences.append(actions)
    rates, primitives = [], 0
    for k, actions in enumerate(sequences):
        wins = 0
        for j in range(placements):
            success, _, executed = run_episode(env, FRESH_SEED0 + k * placements + j, lambda env, obs: actions)
            wins += success
            primitives += len(executed)
        rates.append(wins / placements)
    return sources / tried, np.array(rates), primitives


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--tasks', default='lift,stack,pick_place')
    parser.add_argument('--sources', type=int, default=20, help='solving sequences per task')
    parser.add_argument('--placements', type=int, default=25, help='fresh placements each sequence is replayed on')
    args = parser.parse_args()
    print(f'{"task":<12} {"oracle":>7} {"open-loop replay: mean":>23} {"best":>6} {"worst":>6} '
          f'{"sequences at 0":>15} {"primitives/s":>13}')
    for task in args.tasks.split(','):
        start = time.perf_counter()
        oracle, rates, primitives = replay_rates(task, args.sources, args.placements)
        rate = primitives / (time.perf_counter() - start)
        print(f'{task:<12} {oracle:>7.0%} {rates.mean():>23.1%} {rates.max():>6.0%} {rates.min():>6.0%} '
              f'{int((rates == 0).sum()):>9}/{len(rates):<5} {rate:>13.0f}', flush=True)


if __name__ == '__main__':
    main()
