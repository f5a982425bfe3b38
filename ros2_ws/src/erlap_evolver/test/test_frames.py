"""Object-frame genes and executions of individuals on the embedded MuJoCo core (no ROS nodes)."""

import json
import math

import numpy as np
import pytest
from erlap_core.experience import roll_out
from erlap_evolver.config import EvolverConfig
from erlap_evolver.execution import execute
from erlap_evolver.frames import GRIP, SceneFrames, fold
from erlap_evolver.operators import Gene, Library, OperatorConfig, mutate
from erlap_evolver.population import Individual, Populations, PopulationsMismatch
from erlap_sim.embedded import EmbeddedEnv, oracle_choice
from erlap_sim.tasks import TASKS

FRESH = 1_000_000      # placements no source episode used


def library(env: EmbeddedEnv) -> Library:
    info = env.info
    return Library.from_info(info)


def oracle_episode(env: EmbeddedEnv, seed: int):
    """The task's scripted oracle, recorded with the states before each primitive."""
    return roll_out(env, oracle_choice(env), lambda e: None, f'oracle-{seed}', seed)


def solving_individual(env: EmbeddedEnv, frames: SceneFrames | None, seed: int = 0) -> Individual:
    record = oracle_episode(env, seed)
    assert record.success
    genes = [Gene(t, np.asarray(p, np.float32)) for t, p in record.primitives]
    if frames is not None:
        genes = frames.encode_sequence(genes, record.states)
    return Individual('oracle', genes, record.fitness, 'rl', seed)


def successes_on_fresh_placements(env, individual, frames, n=20) -> int:
    return sum(execute(individual, env, frames, None, lambda e: None, f'x{k}', FRESH + k, 'p_s').success
               for k in range(n))


@pytest.fixture(scope='module')
def stack():
    env = EmbeddedEnv('stack')
    return env, SceneFrames(env.spec)


def test_an_oracle_stack_sequence_encoded_on_one_placement_solves_fresh_ones(stack):
    env, frames = stack
    ind = solving_individual(env, frames)
    # grasp A, lift A, release onto B: the carried cube and the one below are other anchors (the last
    # reach, above A now resting on B, may take either)
    assert [g.anchor for g in ind.genes][:3] == [0, 0, 1]
    assert successes_on_fresh_placements(env, ind, frames) >= 18
    # the same sequence as world-frame genes: the paper's individual, replayed where the cubes were
    assert successes_on_fresh_placements(env, solving_individual(env, None), None) <= 2


@pytest.mark.parametrize('task', sorted(TASKS))
def test_every_task_s_oracle_sequence_as_object_frame_genes_solves_fresh_placements(task):
    """What a new task must allow: its scene elements carry a solving sequence to placements it never saw."""
    env = EmbeddedEnv(task, 'dense' if TASKS[task].dense else 'sparse')
    frames = SceneFrames(env.spec)
    assert successes_on_fresh_placements(env, solving_individual(env, frames), frames, n=10) >= 9


def test_decoding_on_the_encoding_state_gives_back_the_parameters(stack):
    env, frames = stack
    record = oracle_episode(env, 3)
    for (ptype, params), state in zip(record.primitives, record.states):
        gene = frames.encode(Gene(ptype, np.asarray(params, np.float32)), state)
        assert gene.anchor is not None and gene.local.shape == (4,)
        decoded = frames.decode(gene, state)
        assert np.allclose(decoded[:3], params[:3], atol=1e-5)
        # yaw comes back modulo the gripper's half turn
        spec = env.env.library[ptype]
        yaw, back = (spec.denormalize(np.asarray(v, float))[3] for v in (params, decoded))
        assert abs(fold(yaw - back, math.pi)) < 1e-4


def test_a_quarter_turn_of_a_cube_decodes_to_the_same_grasp(stack):
    env, frames = stack
    obs = env.reset(5)[0].copy()
    layout = {f.name: slice(f.start, f.start + f.size) for f in env.spec.observation_layout}
    quat = layout['cube_a_quat']
    grasp = env.env.library[1].normalize(np.array([*obs[layout['cube_a_pos']], 0.3]))    # at cube A, yaw 0.3
    gene = frames.encode(Gene(1, grasp.astype(np.float32)), obs)
    assert gene.anchor == 0
    w, x, y, z = obs[quat]
    turned = obs.copy()
    # cube A turned a quarter about z: q * (cos 45°, 0, 0, sin 45°)
    c = s = math.sqrt(0.5)
    turned[quat] = [w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s]
    assert np.allclose(frames.decode(gene, turned), frames.decode(gene, obs), atol=1e-5)


def test_round_objects_and_places_keep_world_yaw():
    env = EmbeddedEnv('pick_place')
    frames = SceneFrames(env.spec)
    assert [(a.name, a.orientation) for a in frames.anchors] == [('can', None), ('bin', None)]
    obs = env.reset(0)[0]
    params = np.array([0.1, -0.4, -0.8, 0.5], np.float32)
    gene = frames.encode(Gene(0, params), obs)
    assert np.allclose(frames.decode(gene, obs), params, atol=1e-5)


def test_anchor_rules_pick_the_grip_only_while_holding():
    env = EmbeddedEnv('lift')
    rule = SceneFrames(env.spec, 'grip_when_holding')
    record = oracle_episode(env, 1)            # grasp the cube, then reach up holding it
    anchors = [rule.encode(Gene(t, np.asarray(p, np.float32)), s).anchor
               for (t, p), s in zip(record.primitives, record.states)]
    assert anchors == [0, GRIP]
    assert [SceneFrames(env.spec).encode(Gene(t, np.asarray(p, np.float32)), s).anchor
            for (t, p), s in zip(record.primitives, record.states)] == [0, 0]
    with pytest.raises(ValueError, match='anchor_rule'):
        SceneFrames(env.spec, 'closest')


def test_gaussian_disturbance_of_object_genes_is_in_cm_and_degrees(stack):
    env, frames = stack
    ind = solving_individual(env, frames)
    only_gauss = OperatorConfig(replace_prob=0, delete_prob=0, add_prob=0, gauss_prob=1,
                                gauss_sigma_cm=2.0, gauss_sigma_deg=10.0)
    rng = np.random.default_rng(0)
    moves = np.array([[c.local - p.local for c, p in zip(mutate(ind.genes, library(env), only_gauss, rng)[0],
                                                         ind.genes)] for _ in range(400)])
    assert moves[..., :3].std() == pytest.approx(0.02, rel=0.1)
    assert moves[..., 3].std() == pytest.approx(math.radians(10.0), rel=0.1)
    assert all(np.array_equal(c.params, p.params) for c, p in zip(mutate(ind.genes, library(env), only_gauss, rng)[0],
                                                                   ind.genes))


def test_an_execution_cut_short_leaves_the_individual_whole_and_its_flags_set():
    env = EmbeddedEnv('lift')
    # this grasp pinches the cube's edge against the table and throws it off (erlap_sim's test_env), which
    # ends the episode after the first of three primitives
    throw = Gene(1, np.array([0.65, -0.21, -0.93, 0.67], np.float32))
    flagged = Gene(0, np.zeros(4, np.float32), reinstantiate=True)
    ind = Individual('pd-1', [throw, flagged, Gene(3, np.zeros(1, np.float32))], 0.0, 'mutation_add', 96)
    before = json.dumps(ind.to_json())
    asked = []

    def instantiate(state, ptype):
        asked.append(ptype)
        return np.zeros(4, np.float32)

    pops = Populations(library(env), EvolverConfig())
    pops._enter_development(ind)
    record = execute(ind, env, None, instantiate, lambda e: None, 'pd-1#1', 96, 'p_d')
    assert len(record.primitives) == 1 and not record.success
    pops.record(ind, 'p_d', record.fitness, record.success)
    assert json.loads(before)['genes'] == ind.to_json()['genes']
    # a full execution asks the parameter network for the flagged primitive, and so does the next one
    for k in range(2):
        execute(ind, env, None, instantiate, lambda e: None, f'pd-1#{k + 2}', 0, 'p_d')
    assert asked == [0, 0] and ind.genes[1].reinstantiate


def test_populations_keep_their_gene_frame_and_refuse_the_other(tmp_path):
    env = EmbeddedEnv('reach')
    objects = Populations(library(env), EvolverConfig(gene_frame='object'))
    objects.offer_rl(Individual('rl-0', [Gene(0, np.zeros(4, np.float32), anchor=0,
                                              local=np.zeros(4, np.float32))], 0.5, 'rl', 0))
    objects.save(tmp_path / 'object.json')
    world = Populations(library(env), EvolverConfig(gene_frame='world'))
    with pytest.raises(PopulationsMismatch, match='object-frame genes.*gene_frame:=object'):
        world.load(tmp_path / 'object.json')
    again = Populations(library(env), EvolverConfig(gene_frame='object'))
    again.load(tmp_path / 'object.json')
    assert again.success[0].genes[0].anchor == 0
    # a file from before gene frames (version 1) holds world-frame genes
    old = objects.to_json()
    old.pop('gene_frame'), old.pop('anchor_rule')
    old['version'] = 1
    (tmp_path / 'v1.json').write_text(json.dumps(old))
    world.load(tmp_path / 'v1.json')
    with pytest.raises(PopulationsMismatch, match='written before gene frames existed'):
        Populations(library(env), EvolverConfig(gene_frame='object')).load(tmp_path / 'v1.json')


def test_the_outcome_of_an_execution_is_where_it_left_the_movable_objects():
    env = EmbeddedEnv('stack', 'dense', 'primitives')
    frames = SceneFrames(env.spec)
    record = roll_out(env, oracle_choice(env), lambda e: None, 'oracle', seed=3)
    task, data = env.env.task, env.env.data
    assert record.success and record.final_state is not None
    assert frames.outcome(record.final_state) == pytest.approx(
        np.concatenate([task.pos(data, 'cube_a'), task.pos(data, 'cube_b')]), abs=1e-5)
