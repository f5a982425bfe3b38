"""Conversions between the plain experience types and erlap_msgs."""

from __future__ import annotations

import numpy as np
from erlap_msgs.msg import Primitive, PrimitiveSequence, Transition

from .experience import ActionSpace, EnvInfo, EpisodeRecord, Experience


def floats(values) -> list[float]:
    """A float32[] message field from any array-like (rosidl takes Python floats, not numpy scalars)."""
    return np.asarray(values, np.float64).ravel().tolist()


def info_from_spec(spec, library: str) -> EnvInfo:
    """An EnvInfo from an erlap_msgs/TaskSpec (or the sim's own TaskSpec: the fields are the same)."""
    types = tuple(int(p.type) for p in spec.primitives)
    return EnvInfo(spec.task, spec.reward_mode, library, int(spec.observation_dim),
                   ActionSpace(types, tuple(len(p.low) for p in spec.primitives)),
                   tuple(int(p.execution_length) for p in spec.primitives), int(spec.max_execution_length),
                   round(float(spec.success_reward), 6))     # float32 on the wire: 0.13 arrives as 0.1299999952


def experience_to_msg(e: Experience, task: str, stamp) -> Transition:
    msg = Transition(episode_id=e.episode_id, step=e.step, task=task, state=floats(e.state),
                     reward=float(e.reward), next_state=floats(e.next_state),
                     terminal=bool(e.terminal), truncated=bool(e.truncated), success=bool(e.success),
                     execution_length=int(e.execution_length), source=e.source)
    msg.header.stamp = stamp
    msg.primitive = Primitive(type=int(e.ptype), params=floats(e.params))
    return msg


def msg_to_experience(msg: Transition) -> Experience:
    return Experience(msg.episode_id, msg.step, np.asarray(msg.state, np.float32), int(msg.primitive.type),
                      np.asarray(msg.primitive.params, np.float32), float(msg.reward),
                      np.asarray(msg.next_state, np.float32), msg.terminal, msg.truncated, msg.success,
                      msg.execution_length, msg.source)


def sequence_to_msg(record: EpisodeRecord, task: str, origin: str = 'rl') -> PrimitiveSequence:
    return PrimitiveSequence(
        id=record.episode_id, fitness=float(record.fitness), origin=origin, task=task, seed=record.seed,
        success=record.success, execution_length=record.execution_length, lost=record.lost,
        progress=float(record.progress),
        primitives=[Primitive(type=int(t), params=floats(p)) for t, p in record.primitives],
        start_states=floats(np.concatenate(record.states)) if record.states else [])


def msg_to_record(msg: PrimitiveSequence, obs_dim: int) -> EpisodeRecord:
    """The sequence as an EpisodeRecord; ValueError if its start states do not fit its primitives."""
    primitives = [(int(p.type), np.asarray(p.params, np.float32)) for p in msg.primitives]
    states = np.asarray(msg.start_states, np.float32)
    if states.size not in (0, len(primitives) * obs_dim):
        raise ValueError(f'{msg.id!r} carries {states.size} start-state values for {len(primitives)} primitives '
                         f'of a {obs_dim}-value observation')
    return EpisodeRecord(msg.id, int(msg.seed), primitives, list(states.reshape(-1, obs_dim)) if states.size else [],
                         float(msg.fitness), bool(msg.success), int(msg.execution_length),
                         # bags recorded before sequences carried how they ended have neither field
                         terminal=bool(msg.success or getattr(msg, 'lost', False)),
                         progress=float(getattr(msg, 'progress', 0.0)))
