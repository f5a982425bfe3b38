"""What a run's populations do: every individual of P_s and P_d executed on fresh placements.

  scripts/bench populations runs/<run> [--placements 5]

Reads <run>/populations.json (what the evolver node saves) and executes each individual the way the evolver
does (``erlap_evolver.execution.execute``) on ``--placements`` placements no run used, on the embedded
MuJoCo core (no ROS). Flagged genes, which the learner instantiates afresh at every execution, get uniformly
random parameters here. One row per individual: the fitness and progress the evolver estimated, then over
the placements the success rate, the mean progress along the task's formula, and how many executions
pressed: ended a primitive with both pads on the carried object (robosuite's grasp test, the dense
rewards') while the fingers were closed, so nothing was between them (``Task.held``). A population that
the formula's ranks fill with presses has stopped searching: a press cannot lead to carrying the object.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from erlap_core.cpu import machine_line
from erlap_evolver.execution import execute
from erlap_evolver.frames import SceneFrames
from erlap_evolver.population import Individual
from erlap_sim.embedded import EmbeddedEnv

FRESH_SEED0 = 3_000_000     # placements no training run uses (runs' placements count up from their seed)


class PressWatch:
    """The env, noting after every primitive whether the carried object is pressed rather than held."""

    def __init__(self, env: EmbeddedEnv):
        self.env, self.pressed = env, False
        self.task, self.data = env.env.task, env.env.data

    def reset(self, seed: int):
        self.pressed = False
        return self.env.reset(seed)

    def step(self, ptype, params, while_waiting=None):
        out = self.env.step(ptype, params, while_waiting)
        geoms = self.task.carried_geoms
        if geoms and self.task.grasped(self.data, geoms) and not self.task.held(self.data, geoms):
            self.pressed = True
        return out


def replay(individual: Individual, watch: PressWatch, frames: SceneFrames, placements: int,
           rng: np.random.Generator) -> tuple[float, float, int]:
    """Success rate, mean progress and pressing executions of ``individual`` over fresh placements."""
    space = watch.env.info.space

    def instantiate(_state, ptype):
        return rng.uniform(-1, 1, space.param_dims[space.types.index(ptype)]).astype(np.float32)

    successes, progress, pressed = 0, 0.0, 0
    for k in range(placements):
        record = execute(individual, watch, frames, instantiate, lambda _: None, 'replay', FRESH_SEED0 + k, 'p_s')
        successes += record.success
        progress += record.progress
        pressed += watch.pressed
    return successes / placements, progress / placements, pressed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('run', type=Path, help='a training run directory (with populations.json)')
    parser.add_argument('--placements', type=int, default=5, help='fresh placements each individual runs on')
    args = parser.parse_args()
    config = json.loads((args.run / 'config.json').read_text())
    populations = json.loads((args.run / 'populations.json').read_text())
    env = EmbeddedEnv(config['task'], config['reward_mode'])
    watch, frames = PressWatch(env), SceneFrames(env.spec, populations['anchor_rule'])
    rng = np.random.default_rng(0)
    print(machine_line())
    print(f'{args.run}: {config["task"]} ({config["reward_mode"]}), {args.placements} fresh placements each')
    print(f'{"population":<11} {"id":<10} {"lineage":<10} {"genes":>5} {"fitness":>7} {"progress":>8}   '
          f'{"success":>7} {"progress":>8} {"pressed":>7}')
    for name in ('success', 'development'):
        rows = []
        for entry in populations[name]:
            individual = Individual.from_json(entry)
            rows.append(replay(individual, watch, frames, args.placements, rng))
            print(f'{"P_s" if name == "success" else "P_d":<11} {individual.id:<10} {individual.lineage:<10} '
                  f'{len(individual.genes):>5} {individual.fitness:>7.3f} {individual.progress:>8.3f}   '
                  f'{rows[-1][0]:>7.0%} {rows[-1][1]:>8.3f} {rows[-1][2]:>4}/{args.placements}', flush=True)
        if rows:
            success, progress, pressed = np.array(rows).T
            print(f'{name} population: success {success.mean():.0%}, progress {progress.mean():.3f}, '
                  f'{int((pressed > 0).sum())} of {len(rows)} individuals pressed, '
                  f'{int(pressed.sum())} of {len(rows) * args.placements} executions')


if __name__ == '__main__':
    main()
