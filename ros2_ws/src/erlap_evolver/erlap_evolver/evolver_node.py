"""evolver_node: the EA module of ERLAP as a ROS 2 node.

  /erlap/rl_sequences           (sub) erlap_msgs/PrimitiveSequence   S_RL of every RL episode
  /erlap/experience             (pub) erlap_msgs/Transition          every executed transition, source p_s / p_d
  /erlap/population             (pub) erlap_msgs/PopulationSummary   sizes, fitness, origins
  /erlap/instantiate_primitive  (client) the learner's parameter networks, for re-instantiated primitives
  reset_episode, step_primitive (client) the sim (or a driver), in the evolver's own session

Populations are saved atomically to ``state_path`` and reloaded on start; ``evolver.json`` beside it holds
the parameters the node runs with, as resolved (rank and kept successes by reward mode among them), so a
resumed run can continue with them. If the sim or the learner is absent or restarts, the node logs it, waits
and retries.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import fields
from pathlib import Path

import numpy as np
from erlap_core.calls import call_service_retrying, run_node
from erlap_core.experience import EVOLVER_STEPS_PER_RL_STEP, Experience
from erlap_core.files import write_json
from erlap_core.messages import experience_to_msg, floats, msg_to_record
from erlap_core.sim_client import SimClient
from erlap_core.topics import (
    EXPERIENCE_QOS,
    EXPERIENCE_TOPIC,
    INSTANTIATE_SERVICE,
    LIVE_EXPERIENCE_QOS,
    POPULATION_TOPIC,
    RL_SEQUENCES_TOPIC,
    STATUS_QOS,
)
from erlap_msgs.msg import PopulationSummary, PrimitiveSequence, Transition
from erlap_msgs.srv import InstantiatePrimitive
from rclpy.node import Node

from .config import EvolverConfig
from .evolver import Evolver, check_placement
from .frames import OBJECT_FRAME, SceneFrames
from .operators import Library, OperatorConfig
from .population import Populations, PopulationsMismatch


class EvolverNode(Node):
    def __init__(self):
        super().__init__('evolver')
        self.sim = SimClient.from_parameters(self, 'evolver')
        self.declare_parameter('state_path', 'runs/evolver/populations.json')
        self.declare_parameter('success_share', 0.5)      # share of executions drawn from P_s (rest: P_d)
        # EA transitions per RL transition at most: 1.0 = the paper's fairness rule (half of all env steps
        # from the networks, half from the populations); 0 = no limit
        self.declare_parameter('steps_per_rl_step', EVOLVER_STEPS_PER_RL_STEP)
        self.declare_parameter('save_every', 10)          # executions between saves of the populations
        self.declare_parameter('summary_period', 5.0)     # s between population summaries
        self.declare_parameter('deterministic_instantiation', False)   # mean instead of sampled params
        # where an individual runs: 'fresh' = a new placement every execution (the environment's initial-
        # state distribution, so the fitness averages over scenes); 'own' = the placement it came from
        self.declare_parameter('placement', 'fresh')
        # rank and keep_instantiated_successes default by reward mode and task; a params file or -p still
        # sets them
        for name, default in EvolverConfig.defaults(self.sim.reward_mode, self.sim.task).items():
            self.declare_parameter(name, default)
        for f in fields(OperatorConfig):
            self.declare_parameter(f.name, f.default)
        value = {name: p.value for name, p in self.get_parameters_by_prefix('').items()}
        self.value = value
        check_placement(value['placement'])
        self.config = EvolverConfig.from_dict(value)
        self.state_path = Path(value['state_path'])
        self.rng = np.random.default_rng(self.config.seed + 1)
        kept = 'kept' if self.config.keep_instantiated_successes else 'not kept'
        self.get_logger().info(f'{self.sim.reward_mode} reward: P_s ranked by {self.config.rank}, successes of '
                               f're-instantiated primitives {kept}')
        self.record_settings()

        self.instantiate_client = self.create_client(InstantiatePrimitive, INSTANTIATE_SERVICE)
        self.experience_pub = self.create_publisher(Transition, EXPERIENCE_TOPIC, EXPERIENCE_QOS)
        self.summary_pub = self.create_publisher(PopulationSummary, POPULATION_TOPIC, STATUS_QOS)
        self.rl_sequences: deque[PrimitiveSequence] = deque()
        self.create_subscription(PrimitiveSequence, RL_SEQUENCES_TOPIC, lambda m: self.rl_sequences.append(m),
                                 LIVE_EXPERIENCE_QOS)
        self.stop = threading.Event()
        self.evolver: Evolver | None = None
        self.frames: SceneFrames | None = None
        self.task = value['task']
        self.obs_dim = 0

    # -- setup ----------------------------------------------------------------------------------------
    def record_settings(self) -> None:
        """evolver.json beside the populations: every parameter as this node resolved it."""
        write_json(self.state_path.with_name('evolver.json'), {'reward_mode': self.sim.reward_mode,
                                                               'parameters': self.value})

    def connect(self) -> None:
        info = self.sim.connect(self.stop)
        if info is None:
            return
        self.task, self.obs_dim = info.task, info.obs_dim
        library = Library.from_info(info)
        if self.config.gene_frame == OBJECT_FRAME:
            self.frames = SceneFrames(self.sim.spec, self.config.anchor_rule)
        populations = Populations(library, self.config)
        if self.state_path.is_file():
            self.reload(populations)
        self.evolver = Evolver(populations, self.sim, self.frames, self.instantiate, self.publish, self.rng,
                               steps_per_rl_step=float(self.value['steps_per_rl_step']),
                               success_share=float(self.value['success_share']), placement=self.value['placement'],
                               warn=lambda message: self.get_logger().warn(message, throttle_duration_sec=30.0))
        self.get_logger().info(
            f'evolving {info.task} sequences ({self.config.gene_frame}-frame genes'
            f'{f", anchors {[a.name for a in self.frames.anchors]}" if self.frames else ""}): |P_s| <= '
            f'{self.config.success_size}, |P_d| <= {self.config.development_size}, T = {self.config.evolve_every}, '
            f'C = {self.config.ucb_c}')

    def reload(self, populations: Populations) -> None:
        """Continue the saved populations. A file of the other gene frame stops the node (PopulationsMismatch);
        an unreadable one is moved aside, not overwritten, and the populations start empty."""
        try:
            populations.load(self.state_path)
        except PopulationsMismatch as err:
            raise PopulationsMismatch(f'cannot continue {self.state_path}: {err}') from None
        except (OSError, ValueError, KeyError, TypeError) as err:
            aside = self.state_path.with_name(f'{self.state_path.name}.unreadable-{time.strftime("%Y%m%d-%H%M%S")}')
            self.state_path.replace(aside)
            self.get_logger().error(f'cannot reload {self.state_path} ({err!r}); moved it to {aside}, starting empty')
            return
        s = populations.summary()
        self.get_logger().info(f'reloaded populations from {self.state_path}: |P_s| {s["success_size"]}, '
                               f'|P_d| {s["development_size"]}, {s["executions"]} executions')

    # -- execution ------------------------------------------------------------------------------------
    def instantiate(self, state: np.ndarray, ptype: int) -> np.ndarray | None:
        """The learner's parameters for a flagged primitive; waits (with a log line) while it is absent.
        None once the node is stopping."""
        request = InstantiatePrimitive.Request(state=floats(state), type=ptype,
                                               deterministic=bool(self.value['deterministic_instantiation']))
        while not self.stop.is_set():
            if self.instantiate_client.wait_for_service(timeout_sec=1.0):
                try:
                    response = call_service_retrying(self.instantiate_client, request,
                                                     float(self.value['sim_timeout']))
                except ConnectionError as err:
                    self.get_logger().warn(f'learner: {err}; retrying', throttle_duration_sec=10.0)
                    continue
                if response.error_code == InstantiatePrimitive.Response.OK:
                    self.populations.instantiations += 1
                    return np.asarray(response.params, np.float32)
                if response.error_code != InstantiatePrimitive.Response.NOT_READY:
                    raise ValueError(f'the learner refused to instantiate type {ptype}: {response.error_message}')
            self.get_logger().info('waiting for the learner (instantiate_primitive)...', throttle_duration_sec=10.0)
        return None

    def publish(self, e: Experience) -> None:
        self.experience_pub.publish(experience_to_msg(e, self.task, self.get_clock().now().to_msg()))

    @property
    def populations(self) -> Populations | None:
        return self.evolver and self.evolver.populations

    def step(self) -> bool:
        """Take in RL sequences, evolve when due, execute one individual. False when there was nothing to do."""
        while self.rl_sequences:
            msg = self.rl_sequences.popleft()
            try:
                record = msg_to_record(msg, self.obs_dim)
            except ValueError as err:
                self.evolver.rl_steps += len(msg.primitives)     # its env steps were taken all the same
                self.get_logger().warn(f'ignored RL sequence: {err}')
                continue
            try:
                self.evolver.offer(record)
            except ValueError as err:
                self.get_logger().warn(f'ignored RL sequence: {err}')
        return self.evolver.step(self.stop.is_set)

    def publish_summary(self) -> None:
        s = self.populations.summary()
        msg = PopulationSummary(**s)
        msg.header.stamp = self.get_clock().now().to_msg()
        self.summary_pub.publish(msg)
        self.get_logger().info(
            f'P_s {s["success_size"]} of {s["success_lineages"]} lineages (best {s["success_best"]:.3f}, mean '
            f'{s["success_mean"]:.3f}) | P_d {s["development_size"]} of {s["development_lineages"]} lineages (best '
            f'{s["development_best"]:.3f}) | rl seen {s["rl_sequences_seen"]} | '
            f'executions {s["executions"]} ({s["instantiations"]} primitives instantiated, '
            f'{self.populations.instantiated_kept} successes kept) | generations {self.populations.generations}')

    def run(self) -> None:
        self.connect()
        if self.populations is None:
            return
        period, save_every = float(self.value['summary_period']), int(self.value['save_every'])
        next_summary, saved_at = time.monotonic() + period, self.populations.executions
        try:
            while not self.stop.is_set():
                try:
                    busy = self.step()
                except (ConnectionError, ValueError) as err:
                    self.get_logger().warn(f'execution aborted: {err}; waiting for the sim and retrying',
                                           throttle_duration_sec=5.0)
                    self.sim.wait_for_sim(2.0)
                    busy = True
                if not busy:
                    time.sleep(0.05)
                if self.populations.executions - saved_at >= save_every:
                    self.populations.save(self.state_path)
                    saved_at = self.populations.executions
                if time.monotonic() >= next_summary:
                    next_summary = time.monotonic() + period
                    self.publish_summary()
        finally:
            self.populations.save(self.state_path)
            self.get_logger().info(f'stopped; populations saved to {self.state_path}')


def main(args=None):
    run_node(EvolverNode, args)


if __name__ == '__main__':
    main()
