"""What a perfect individual can score: a solving primitive sequence, replayed on fresh placements, per gene frame.

  scripts/bench open_loop [--tasks lift,stack,...] [--sources 20] [--placements 25]
                          [--frames world,object] [--rules nearest_xy,nearest_xyz,grip_when_holding]
  scripts/bench open_loop --from-run runs/<run> [--placements 25] [--frames ...] [--rules ...]

An individual in P_s / P_d is a fixed primitive sequence, and the evolver executes it on a fresh placement
each time (``placement: fresh``), so its fitness is the average over placements. For each task this takes
the scripted oracle's sequence on ``--sources`` placements where the oracle succeeded (with the state before
each primitive, as an RL episode's S_RL carries them), encodes it as world-frame genes (the paper's:
absolute parameters) and as object-frame genes under each anchor rule, and executes each individual the way
the evolver does (``erlap_evolver.execution.execute``) on ``--placements`` placements no source used. The
success rate bounds how often the best possible individual can put successful experience into D.
With ``--from-run`` the sources are instead the learner's own successful RL sequences of a training run
(read from its bag), one row each: how far the successes the populations actually got would carry. No
ROS: the embedded MuJoCo core only.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from erlap_core.cpu import machine_line
from erlap_core.experience import roll_out
from erlap_core.messages import msg_to_record
from erlap_evolver.execution import execute
from erlap_evolver.frames import ANCHOR_RULES, GENE_FRAMES, OBJECT_FRAME, SceneFrames
from erlap_evolver.operators import Gene
from erlap_evolver.population import Individual
from erlap_sim.embedded import EmbeddedEnv, oracle_choice
from erlap_sim.tasks import TASKS

FRESH_SEED0 = 1_000_000     # replay placements: far from the source seeds 0, 1, ...


def solving_sequences(env: EmbeddedEnv, n: int):
    """(oracle success rate over the seeds tried, n solving records with their start states)."""
    records, tried = [], 0
    while len(records) < n:
        record = roll_out(env, oracle_choice(env), lambda e: None, f'oracle-{tried}', tried)
        tried += 1
        if record.success:
            records.append(record)
    return n / tried, records


def replays(env: EmbeddedEnv, record, frames: SceneFrames | None, seeds) -> list:
    """The source episode's sequence as an individual (world genes, or object genes if ``frames``), executed
    the way the evolver does on each placement of ``seeds``."""
    genes = [Gene(t, np.asarray(p, np.float32)) for t, p in record.primitives]
    if frames is not None:
        genes = frames.encode_sequence(genes, record.states)
    ind = Individual(record.episode_id, genes, record.fitness, 'rl', record.seed)
    return [execute(ind, env, frames, None, lambda e: None, 'replay', seed, 'p_s') for seed in seeds]


def replay_rates(env: EmbeddedEnv, records, frames: SceneFrames | None, placements: int) -> tuple[np.ndarray, int]:
    """Per-source success rates over fresh placements, and the primitives executed."""
    rates, primitives = [], 0
    for k, record in enumerate(records):
        runs = replays(env, record, frames, range(FRESH_SEED0 + k * placements, FRESH_SEED0 + (k + 1) * placements))
        rates.append(np.mean([run.success for run in runs]))
        primitives += sum(len(run.primitives) for run in runs)
    return np.array(rates), primitives


def rl_successes(run: Path, obs_dim: int):
    """The successful RL sequences (S_RL with their start states) in a training run's bag."""
    from erlap_recorder.bag import read_messages
    return [msg_to_record(msg, obs_dim) for _, msg in read_messages(run / 'bag', {'erlap_msgs/msg/PrimitiveSequence'})
            if msg.success]


def replay_run(run: Path, variants, placements: int, most: int) -> None:
    """One row per successful RL sequence of ``run`` (the first ``most``): its success rate on fresh
    placements and its mean fitness there (what the populations' fitness estimates), per gene frame."""
    config = json.loads((run / 'config.json').read_text())
    env = EmbeddedEnv(config['task'], config['reward_mode'])
    records = rl_successes(run, env.info.obs_dim)
    print(f'{run}: {config["task"]} ({config["reward_mode"]}), {len(records)} successful RL episodes'
          f'{f"; the first {most}" if len(records) > most else ""}')
    records = records[:most]
    names = [f'{frame} ({rule})' if rule else frame for frame, rule in variants]
    print(f'{"sequence":<14} {"primitives":>10} {"fitness":>7}  ' + '  '.join(f'{n + " (f)":>26}' for n in names))
    totals = np.zeros((len(variants), 2))
    frames_of = [SceneFrames(env.spec, rule) if frame == OBJECT_FRAME else None for frame, rule in variants]
    for record in records:
        cells = []
        for k, frames in enumerate(frames_of):
            runs = replays(env, record, frames, range(FRESH_SEED0, FRESH_SEED0 + placements))
            cell = (np.mean([r.success for r in runs]), np.mean([r.fitness for r in runs]))
            totals[k] += cell
            cells.append(f'{cell[0]:>19.0%} ({cell[1]:.2f})')
        print(f'{record.episode_id:<14} {len(record.primitives):>10} {record.fitness:>7.2f}  ' + '  '.join(cells),
              flush=True)
    if records:
        print(f'{"mean":<14} {"":>10} {"":>7}  ' +
              '  '.join(f'{t[0] / len(records):>19.1%} ({t[1] / len(records):.2f})' for t in totals))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--tasks', default='lift,pick_place,stack,nut_assembly,peg_insert,cleanup,put_into_drawer')
    parser.add_argument('--sources', type=int, default=20,
                        help='solving sequences per task (with --from-run: the first N)')
    parser.add_argument('--placements', type=int, default=25, help='fresh placements each sequence is replayed on')
    parser.add_argument('--frames', default=','.join(GENE_FRAMES))
    parser.add_argument('--rules', default=','.join(ANCHOR_RULES), help='anchor rules of object-frame genes')
    parser.add_argument('--from-run', type=Path, help='replay the successful RL sequences of this training run')
    args = parser.parse_args()
    print(machine_line(), flush=True)
    variants = [(frame, rule) for frame in args.frames.split(',')
                for rule in (args.rules.split(',') if frame == OBJECT_FRAME else [''])]
    if args.from_run:
        replay_run(args.from_run, variants, args.placements, args.sources)
        return
    print(f'{"task":<16} {"oracle":>6}  {"genes":<26} {"mean":>6} {"best":>5} {"worst":>6} {"at 0":>6} '
          f'{"primitives/s":>12}')
    for task in args.tasks.split(','):
        env = EmbeddedEnv(task, 'dense' if TASKS[task].dense else 'sparse')
        oracle, records = solving_sequences(env, args.sources)
        for frame, rule in variants:
            frames = SceneFrames(env.spec, rule) if frame == OBJECT_FRAME else None
            start = time.perf_counter()
            rates, primitives = replay_rates(env, records, frames, args.placements)
            rate = primitives / (time.perf_counter() - start)
            name = f'{frame} ({rule})' if rule else frame
            print(f'{task:<16} {oracle:>6.0%}  {name:<26} {rates.mean():>6.1%} {rates.max():>5.0%} {rates.min():>6.0%} '
                  f'{int((rates == 0).sum()):>3}/{len(rates):<2} {rate:>12.0f}', flush=True)


if __name__ == '__main__':
    main()
