"""learner_node: hierarchical SAC against a sim node (or a real-robot driver serving the same interfaces).

Runs RL episodes through the sim's StepPrimitive service in its own session, trains between and during
primitive executions, and talks to the rest of ERLAP over:
  /erlap/experience             erlap_msgs/Transition         publishes its own transitions (source rl);
                                                              adds the evolver's (p_s, p_d) to D
  /erlap/rl_sequences           erlap_msgs/PrimitiveSequence  each finished episode's S_RL and fitness
  /erlap/learner_stats          erlap_msgs/LearnerStats       counters, rates, temperatures
  /erlap/instantiate_primitive  erlap_msgs/srv/InstantiatePrimitive  parameters from pi_p^a(x|s)
Writes <run_dir>/checkpoints/learner.pt (atomically), <run_dir>/episodes.csv and <run_dir>/learner.json
(the settings it runs with, as resolved on this CPU: the update precision among them).
Baselines are modes: no evolver running = MAPLE-like; replay_mode per = MAPLE+PER; library atomic = SAC.
"""

from __future__ import annotations

import csv
import threading
import time
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np
import torch
from erlap_core.calls import run_node
from erlap_core.cpu import cpu_info
from erlap_core.experience import SOURCE_DEVELOPMENT, SOURCE_SUCCESS, SOURCES, EpisodeRecord, Experience
from erlap_core.files import write_json
from erlap_core.messages import experience_to_msg, floats, msg_to_experience, sequence_to_msg
from erlap_core.sim_client import SimClient
from erlap_core.topics import (
    EXPERIENCE_QOS,
    EXPERIENCE_TOPIC,
    INSTANTIATE_SERVICE,
    LIVE_EXPERIENCE_QOS,
    RL_SEQUENCES_TOPIC,
    STATS_TOPIC,
    STATUS_QOS,
)
from erlap_msgs.msg import LearnerStats, PrimitiveSequence, Transition
from erlap_msgs.srv import InstantiatePrimitive
from rclpy.node import Node

from . import checkpoint
from .episode_log import COLUMNS, read_episode_log
from .learner import EVOLVER_SILENCE, EpisodeAborted, Learner, LearnerConfig, RateMeter
from .sac import SACConfig
from .td3 import TD3Config

EXTERNAL_SOURCES = (SOURCE_SUCCESS, SOURCE_DEVELOPMENT)


class LearnerNode(Node):
    # its loop spins the executor while it waits for the sim (run_node): callbacks run between updates
    SPINS_ITSELF = True

    def __init__(self):
        super().__init__('learner')
        # task, reward_mode, library (atomic: flat SAC), ...
        self.sim = SimClient.from_parameters(self, 'learner', spin_here=True)
        self.declare_parameter('run_dir', 'runs/learner')
        self.declare_parameter('resume', False)                # continue from <run_dir>/checkpoints/learner.pt
        self.declare_parameter('checkpoint_every', 100)        # episodes between checkpoints
        self.declare_parameter('checkpoint_period', 60.0)      # ... or s, whichever first: what a crash can cost
        self.declare_parameter('checkpoint_buffer', True)      # include D in checkpoints (exact resume)
        self.declare_parameter('progress_period', 5.0)         # s between progress lines and stats
        self.declare_parameter('torch_threads', 1)             # the sim needs the other core
        for f in fields(LearnerConfig):
            self.declare_parameter(f.name, f.default)
        agent_defaults = {'sac.': SACConfig.defaults(self.sim.reward_mode, self.sim.task),   # a task's own
                          'td3.': {f.name: f.default for f in fields(TD3Config)}}
        for prefix, defaults in agent_defaults.items():
            for name, default in defaults.items():
                self.declare_parameter(prefix + name, list(default) if isinstance(default, tuple) else default)

        p = self.get_parameters_by_prefix('')
        value = {name: param.value for name, param in p.items()}
        self.config = LearnerConfig.from_dict(value)
        self.sac_config = SACConfig.from_dict({f.name: value['sac.' + f.name] for f in fields(SACConfig)})
        self.td3_config = TD3Config.from_dict({f.name: value['td3.' + f.name] for f in fields(TD3Config)})
        if self.config.algorithm == 'td3' and value['library'] != 'atomic':
            raise ValueError(f"algorithm td3 is flat: it needs library atomic, not {value['library']!r}")
        self.run_dir = Path(value['run_dir'])
        self.checkpoint_path = self.run_dir / 'checkpoints' / 'learner.pt'
        torch.set_num_threads(int(value['torch_threads']))

        self.experience_pub = self.create_publisher(Transition, EXPERIENCE_TOPIC, EXPERIENCE_QOS)
        self.sequence_pub = self.create_publisher(PrimitiveSequence, RL_SEQUENCES_TOPIC, EXPERIENCE_QOS)
        self.stats_pub = self.create_publisher(LearnerStats, STATS_TOPIC, STATUS_QOS)
        self.create_subscription(Transition, EXPERIENCE_TOPIC, self.on_transition, LIVE_EXPERIENCE_QOS)
        self.create_service(InstantiatePrimitive, INSTANTIATE_SERVICE, self.on_instantiate)
        self.learner: Learner | None = None
        self.stop = threading.Event()
        self.early: list[Transition] = []     # evolver transitions that arrive before the task spec
        self.wall_origin = time.time()        # episodes.csv's wall_s counts from here (moved on a resume)

    # -- callbacks (executor thread) ------------------------------------------------------------------
    def on_transition(self, msg: Transition) -> None:
        if msg.source not in EXTERNAL_SOURCES:
            return                            # own transitions, evaluation episodes
        if self.learner is None:
            self.early.append(msg)
            return
        try:
            self.learner.add_external(msg_to_experience(msg))
        except (ValueError, IndexError) as err:
            self.get_logger().warn(f'dropped a malformed transition of {msg.episode_id!r}: {err}')

    def on_instantiate(self, request, response):
        if self.learner is None:
            response.error_code = InstantiatePrimitive.Response.NOT_READY
            response.error_message = 'the learner has no task spec yet'
            return response
        info = self.learner.info
        if request.type not in info.space.types:
            response.error_code = InstantiatePrimitive.Response.UNKNOWN_TYPE
            response.error_message = f'type {request.type} is not in the library {list(info.space.types)}'
            return response
        state = np.asarray(request.state, np.float32)
        if state.shape != (info.obs_dim,) or not np.all(np.isfinite(state)):
            response.error_code = InstantiatePrimitive.Response.BAD_STATE
            response.error_message = f'state must hold {info.obs_dim} finite values, got {state.size}'
            return response
        response.params = floats(self.learner.instantiate(state, request.type, request.deterministic))
        return response

    # -- main loop (main thread) ------------------------------------------------------------------------
    def publish_experience(self, e: Experience) -> None:
        self.experience_pub.publish(experience_to_msg(e, self.learner.info.task, self.get_clock().now().to_msg()))

    def publish_episode(self, record: EpisodeRecord) -> None:
        self.sequence_pub.publish(sequence_to_msg(record, self.learner.info.task))
        c = self.learner.counters
        self.episode_log.writerow([c.episodes, c.rl_steps, c.external_transitions, c.low_level_steps,
                                   f'{record.fitness:.6g}', int(record.success), len(record.primitives),
                                   f'{time.time() - self.wall_origin:.2f}'])

    def connect(self) -> None:
        """Wait for the sim, read the task spec, build (or resume) the learner."""
        info = self.sim.connect(self.stop)
        if info is None:
            return
        learner = Learner(info, self.config, self.sac_config, self.publish_experience, self.publish_episode,
                          self.td3_config)
        resumed = ''
        if self.get_parameter('resume').value and self.checkpoint_path.is_file():
            learner.load_state_dict(checkpoint.load(self.checkpoint_path))
            resumed = f', resumed at {learner.counters.rl_steps} steps / {learner.counters.episodes} episodes'
        self.learner = learner
        for msg in self.early:
            self.on_transition(msg)
        self.early.clear()
        self.get_logger().info(
            f'task {info.task} ({info.reward_mode}, {info.library}): obs {info.obs_dim}, types '
            f'{list(info.space.types)}, L {info.max_execution_length}, replay {self.config.replay_mode}, '
            f'discount {learner.sac_config.gamma:g}, absorbing success {learner.sac_config.success_reward:g}'
            f'{", temperatures held until D has a success" if self.config.hold_temperatures_until_success else ""}'
            f'{", success lower bound" if learner.sac_config.success_lower_bound else ""}'
            f'{f", self-imitation {imitation:g}" if (imitation := learner.sac_config.self_imitation) else ""}{resumed}')
        self.record_settings()

    def record_settings(self) -> None:
        """Log and write to learner.json what this run computes with on this CPU."""
        agent, cpu = self.learner.agent, cpu_info()
        self.get_logger().info(f'update precision {agent.update_precision} ({agent.precision_reason}) on '
                               f'{cpu.describe()}, {torch.get_num_threads()} torch threads')
        record = {'update_precision': agent.update_precision, 'precision_reason': agent.precision_reason,
                  'cpu': cpu.record(), 'torch': torch.__version__, 'torch_threads': torch.get_num_threads(),
                  'learner': asdict(self.config), 'sac': asdict(self.learner.sac_config),   # as resolved for the task
                  'td3': asdict(self.td3_config)}
        write_json(self.run_dir / 'learner.json', record)

    def save(self) -> None:
        if self.learner is not None:
            checkpoint.save(self.checkpoint_path,
                            self.learner.state_dict(include_buffer=self.get_parameter('checkpoint_buffer').value))

    def open_episode_log(self):
        """episodes.csv, continued after a resume: rows of episodes after the checkpoint are dropped (those
        episodes run again), so every episode number appears once, and its wall clock goes on from the last
        kept row, so a pause between a stop and its resume is not counted as training time."""
        path, c = self.run_dir / 'episodes.csv', self.learner.counters
        kept = []
        if c.episodes > 0:
            rows = read_episode_log(path)
            kept = [r for r in rows if int(r['episode']) <= c.episodes]
            if len(kept) < len(rows):
                redone = int(rows[-1]['rl_steps']) - c.rl_steps
                self.get_logger().warn(f'{len(rows) - len(kept)} episodes ({redone} RL steps) ran after the checkpoint '
                                       'and are redone')
        trained_s = float(kept[-1].get('wall_s') or 0) if kept else 0.0
        self.wall_origin = time.time() - trained_s
        log_file = open(path, 'w', newline='', buffering=1)
        self.episode_log = csv.writer(log_file)
        self.episode_log.writerow(COLUMNS)
        self.episode_log.writerows([r.get(h) or '' for h in COLUMNS] for r in kept)   # older files: no evolver_steps
        return log_file

    def run(self) -> None:
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.connect()
        if self.learner is None:
            return
        log_file = self.open_episode_log()
        learner, c = self.learner, self.learner.counters
        every = int(self.get_parameter('checkpoint_every').value)
        save_period = float(self.get_parameter('checkpoint_period').value)
        period = float(self.get_parameter('progress_period').value)
        steps_rate, updates_rate = RateMeter(), RateMeter()
        steps_rate.n, updates_rate.n = c.rl_steps, c.updates
        next_report, next_save = time.monotonic() + period, time.monotonic() + save_period
        try:
            while not self.stop.is_set() and not learner.done():
                if learner.wait_for_evolver(self.sim.serve):
                    self.get_logger().warn(
                        f'the evolver sent nothing for {EVOLVER_SILENCE:g} s while behind its share of env steps: '
                        'going on without it (stopped, or its steps_per_rl_step below evolver_steps_per_rl_step?)',
                        throttle_duration_sec=60.0)
                try:
                    learner.run_episode(self.sim)
                except (EpisodeAborted, ConnectionError, ValueError) as err:
                    self.get_logger().warn(f'episode aborted: {err}; waiting for the sim and retrying',
                                           throttle_duration_sec=5.0)
                    self.sim.wait_for_sim(2.0)
                    continue
                if c.episodes % every == 0 or time.monotonic() >= next_save:
                    self.save()
                    next_save = time.monotonic() + save_period
                if time.monotonic() >= next_report:
                    next_report = time.monotonic() + period
                    self.report(steps_rate.rate(c.rl_steps), updates_rate.rate(c.updates))
        finally:
            self.save()
            log_file.close()
            self.get_logger().info(f'stopped at {c.rl_steps} steps, {c.episodes} episodes, {c.updates} updates '
                                   f'({learner.waited_for_evolver:.0f} s waiting for the evolver); '
                                   f'checkpoint {self.checkpoint_path}')

    def report(self, steps_per_s: float, updates_per_s: float) -> None:
        learner, c = self.learner, self.learner.counters
        with learner.lock:
            counts = learner.buffer.counts()
        u = learner.last_update
        alpha_t, alpha_p = (u.alpha_type, u.alpha_param) if u else (learner.agent.alpha_type, learner.agent.alpha_param)
        sources = ' '.join(f'{s} {counts.by_source[s]}' for s in SOURCES)
        ok = 100.0 * counts.successful / max(counts.size, 1)
        self.get_logger().info(
            f'steps {c.rl_steps} | episodes {c.episodes} | success {learner.recent_success_rate():.2f} | '
            f'return {learner.recent_return():.2f} | {steps_per_s:.1f} steps/s | {updates_per_s:.1f} upd/s | '
            f'D {counts.size} ({sources}; {ok:.0f}% successful) | alpha {alpha_t:.3f}/{alpha_p:.3f}')
        msg = LearnerStats(rl_steps=c.rl_steps, low_level_steps=c.low_level_steps, episodes=c.episodes,
                           updates=c.updates, buffer_size=counts.size, buffer_successes=counts.successful,
                           buffer_by_source=[counts.by_source[s] for s in SOURCES], sources=list(SOURCES),
                           recent_success_rate=learner.recent_success_rate(),
                           recent_return=learner.recent_return(), alpha_type=alpha_t, alpha_param=alpha_p,
                           rl_steps_per_sec=steps_per_s, updates_per_sec=updates_per_s)
        msg.header.stamp = self.get_clock().now().to_msg()
        self.stats_pub.publish(msg)


def main(args=None):
    run_node(LearnerNode, args)


if __name__ == '__main__':
    main()
