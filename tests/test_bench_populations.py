"""scripts/bench populations: a run's P_s replayed on fresh placements tells a press from above from a grasp."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from erlap_core.experience import roll_out
from erlap_evolver.frames import SceneFrames
from erlap_evolver.operators import Gene
from erlap_evolver.population import Individual
from erlap_sim.embedded import EmbeddedEnv
from erlap_sim.tasks.base import GRASP, REACH, box_yaw, field, pose

ROOT = Path(__file__).resolve().parents[1]
TASK = 'put_into_drawer'


def sequence(env: EmbeddedEnv, first_two) -> list:
    """The first two primitives of ``first_two(obs)``, rolled out on placement 0, as object-frame genes."""
    actions = iter(first_two(env.env, env.reset(0)[0]))
    record = roll_out(env, lambda obs, _length: next(actions, None), lambda _: None, 'source', 0)
    genes = [Gene(t, np.asarray(p, np.float32)) for t, p in record.primitives]
    return SceneFrames(env.spec, 'nearest_xy').encode_sequence(genes, record.states)


def press(sim, obs):
    cube, yaw = field(sim, obs, 'cube_pos'), box_yaw(field(sim, obs, 'cube_quat'))
    return [pose(sim, GRASP, cube + [0.12, 0.0, 0.0], yaw), pose(sim, REACH, cube + [0.0, 0.0, 0.02], yaw)]


def grasp_and_lift(sim, obs):
    oracle = sim.task.oracle(sim, obs)
    return [next(oracle), next(oracle)]


def test_a_press_counts_as_pressed_and_the_oracle_s_grasp_does_not(tmp_path):
    env = EmbeddedEnv(TASK, 'sparse')
    individuals = [Individual(name, sequence(env, make), 0.0, 'rl', 0)
                   for name, make in (('press', press), ('grasp', grasp_and_lift))]
    (tmp_path / 'config.json').write_text(json.dumps({'task': TASK, 'reward_mode': 'sparse'}))
    (tmp_path / 'populations.json').write_text(json.dumps(
        {'anchor_rule': 'nearest_xy', 'success': [i.to_json() for i in individuals], 'development': []}))
    out = subprocess.run([sys.executable, str(ROOT / 'bench/bench_populations.py'), str(tmp_path), '--placements', '3'],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = {line.split()[1]: line.split() for line in out.splitlines() if line.startswith('P_s ')}
    assert rows['press'][-1] == '3/3' and rows['press'][-2] == '0.000', out      # pressed, no progress
    assert rows['grasp'][-1] == '0/3' and float(rows['grasp'][-2]) > 0.6, out    # held and carried: 2/3
    assert '1 of 2 individuals pressed, 3 of 6 executions' in out, out
