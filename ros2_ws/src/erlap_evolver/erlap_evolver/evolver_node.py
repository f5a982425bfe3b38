"""evolver_node: the EA module of ERLAP as a ROS 2 node.

  /erlap/rl_sequences           (sub) erlap_msgs/PrimitiveSequence   S_RL of every RL episode
  /erlap/experience             (pub) erlap_msgs/Transition          every executed transition, source p_s / p_d
  /erlap/population             (pub) erlap_msgs/PopulationSummary   sizes, fitness, origins
  /erlap/instantiate_primitive  (client) the learner's parameter networks, for re-instantiated primitives
  reset_episode, step_primitive (client) the sim (or a driver), in the evolver's own session

Populations are saved atomically to ``state_path`` and reloaded on start. If the sim or the learner is
absent or restarts, the node logs it, waits and retries.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import fields
from pathlib import Path

import numpy as np
from erlap_learner.ros_env import (EXPERIENCE_QOS, EXPERIENCE_TOPIC, INSTANTIATE_SERVICE, LIVE_EXPERIENCE_QOS,
                                   POPULATION_TOPIC, RL_SEQUENCES_TOPIC, STATUS_QOS, SimClient, call_service,
                                   experience_to_msg, floats, run_node)
from erlap_learner.learner import Experience
from erlap_msgs.msg import PopulationSummary, PrimitiveResult, PrimitiveSequence, Transition
from erlap_msgs.srv import InstantiatePrimitive
from rclpy.node import Node

from .operators import Gene, Library, OperatorConfig
from .population import DEVELOPMENT, SUCCESS, EvolverConfig, Individual, Populations


PLACEMENTS = ('fresh', 'own')


class EvolverNode(Node):
    def __init__(self):
        super().__init__('evolver')
        self.declare_parameter('task', 'lift')
        self.declare_parameter('reward_mode', 'dense')
        self.declare_parameter('library', 'primitives')
        self.declare_parameter('sim_namespace', '')
        self.declare_parameter('session', 'evolver')
        self.declare_parameter('state_path', 'runs/evolver/populations.json')
        self.declare_parameter('success_share', 0.5)      # share of executions drawn from P_s (rest: P_d)
        # EA transitions per RL transition at most: 1.0 = the paper's fairness rule (half of all env steps
        # from the networks, half from the populations); 0 = no limit
        self.declare_parameter('steps_per_rl_step', 1.0)
        self.declare_parameter('save_every', 10)          # executions between saves of the populations
        self.declare_parameter('summary_period', 5.0)     # s between population summaries
        self.declare_parameter('deterministic_instantiation', False)   # mean instead of sampled params
        self.declare_parameter('sim_timeout', 10.0)
        self.declare_parameter('sim_interface', 'service')   # service (step_primitive) | action (execute_primitive)
        # where an individual runs: 'fresh' = a new placement every execution (the environment's initial-
        # state distribution, so the fitness averages over scenes); 'own' = the placement it came from
        self.declare_parameter('placement', 'fresh')
        for f in fields(EvolverConfig):
            if f.name != 'operators':
                self.declare_parameter(f.name, f.default)
        for f in fields(OperatorConfig):
            self.declare_parameter(f.name, f.default)
        value = {name: p.value for name, p in self.get_parameters_by_prefix('').items()}
        self.value = value
        if value['placement'] not in PLACEMENTS:
            raise ValueError(f'placement must be one of {list(PLACEMENTS)}, not {value["placement"]!r}')
        self.config = EvolverConfig.from_dict(value)
        self.state_path = Path(value['state_path'])
        self.rng = np.random.default_rng(self.config.seed + 1)

        self.sim = SimClient(self, value['session'], value['task'], value['reward_mode'], value['library'],
                             value['sim_namespace'], float(value['sim_timeout']), value['sim_interface'])
        self.instantiate_client = self.create_client(InstantiatePrimitive, INSTANTIATE_SERVICE)
        self.experience_pub = self.create_publisher(Transition, EXPERIENCE_TOPIC, EXPERIENCE_QOS)
        self.summary_pub = self.create_publisher(PopulationSummary, POPULATION_TOPIC, STATUS_QOS)
        self.rl_sequences: deque[PrimitiveSequence] = deque()
        self.create_subscription(PrimitiveSequence, RL_SEQUENCES_TOPIC, lambda m: self.rl_sequences.append(m),
                                 LIVE_EXPERIENCE_QOS)
        self.stop = threading.Event()
        self.populations: Populations | None = None
        self.task = value['task']
        self.execution_count = 0
        self.rl_steps = 0          # primitives of the RL sequences received
        self.own_steps = 0         # primitives this node executed

    # -- setup ----------------------------------------------------------------------------------------
    def connect(self) -> None:
        info = self.sim.connect(self.stop)
        if info is None:
            return
        self.task = info.task
        library = Library({t: (d, l) for t, d, l in zip(info.space.types, info.space.param_dims,
                                                         info.execution_lengths)}, info.max_execution_length)
        self.populations = Populations(library, self.config)
        if self.state_path.is_file():
            try:
                self.populations.load(self.state_path)
                self.execution_count = self.populations.executions    # ids continue after a restart
                s = self.populations.summary()
                self.get_logger().info(f'reloaded populations from {self.state_path}: |P_s| {s["success_size"]}, '
                                       f'|P_d| {s["development_size"]}, {s["executions"]} executions')
            except (OSError, ValueError, KeyError) as err:
                self.get_logger().error(f'cannot reload {self.state_path} ({err}); starting empty')
        self.get_logger().info(f'evolving {info.task} sequences: |P_s| <= {self.config.success_size}, |P_d| <= '
                               f'{self.config.development_size}, T = {self.config.evolve_every}, C = {self.config.ucb_c}')

    def individual_from_msg(self, msg: PrimitiveSequence) -> Individual | None:
        genes = [Gene(int(p.type), np.asarray(p.params, np.float32)) for p in msg.primitives]
        if not self.populations.library.valid(genes):
            self.get_logger().warn(f'ignored RL sequence {msg.id!r}: not a valid sequence of this task\'s library')
            return None
        return Individual(msg.id, genes, float(msg.fitness), 'rl', int(msg.seed), success=msg.success)

    # -- execution ------------------------------------------------------------------------------------
    def instantiate(self, state: np.ndarray, ptype: int) -> np.ndarray | None:
        """The learner's parameters for a flagged primitive; waits (with a log line) while it is absent."""
        request = InstantiatePrimitive.Request(state=floats(state), type=ptype,
                                               deterministic=bool(self.value['deterministic_instantiation']))
        while not self.stop.is_set():
            if self.instantiate_client.wait_for_service(timeout_sec=1.0):
                try:
                    response = call_service(self.instantiate_client, request, float(self.value['sim_timeout']))
                except ConnectionError as err:
                    self.get_logger().warn(f'learner: {err}; retrying', throttle_duration_sec=10.0)
                    continue
                if response.error_code == InstantiatePrimitive.Response.OK:
                    return np.asarray(response.params, np.float32)
                if response.error_code != InstantiatePrimitive.Response.NOT_READY:
                    raise ValueError(f'the learner refused to instantiate type {ptype}: {response.error_message}')
            self.get_logger().info('waiting for the learner (instantiate_primitive)...', throttle_duration_sec=10.0)
        return None

    def execute(self, ind: Individual, source: str) -> tuple[float, bool, list[Gene]] | None:
        """Run an individual in the evolver's session; publish each transition. Returns (f, success, genes as
        executed), or None if it could not finish (stop requested, sim gone)."""
        obs, _ = self.sim.reset(ind.seed if self.value['placement'] == 'own' else -1)    # -1: a new placement
        self.execution_count += 1
        episode = f'{ind.id}#{self.execution_count}'     # one id per execution attempt
        executed: list[Gene] = []
        pending: Experience | None = None
        f, success = 0.0, False
        for step, gene in enumerate(ind.genes):
            params = gene.params
            if gene.reinstantiate:
                params = self.instantiate(obs, gene.ptype)
                if params is None:
                    return None
                self.populations.instantiations += 1
            out = self.sim.step(gene.ptype, params)
            if out.error_code == PrimitiveResult.CAP_EXCEEDED:
                break
            if out.error_code:
                raise ValueError(f'the sim refused {ind.id} step {step}: {out.error_message}')
            if pending is not None:
                self.publish(pending)
            pending = Experience(episode, step, obs, gene.ptype, params, out.reward, out.observation,
                                 out.terminal, out.truncated, out.success, out.execution_length, source)
            executed.append(Gene(gene.ptype, np.asarray(params, np.float32)))
            self.own_steps += 1
            f += out.reward
            success = success or out.success
            obs = out.observation
            if out.terminal or out.truncated:
                break
        if pending is None:
            return None
        pending.truncated = pending.truncated or not pending.terminal     # the sequence ended its episode
        self.publish(pending)
        return f, success, executed

    def publish(self, e: Experience) -> None:
        self.experience_pub.publish(experience_to_msg(e, self.task, self.get_clock().now().to_msg()))

    def step(self) -> bool:
        """Take in RL sequences, evolve when due, execute one individual. False when there was nothing to do."""
        pops = self.populations
        while self.rl_sequences:
            msg = self.rl_sequences.popleft()
            self.rl_steps += len(msg.primitives)
            ind = self.individual_from_msg(msg)
            if ind is not None:
                pops.offer_rl(ind)
                if pops.generation_due():
                    pops.evolve()
        ratio = float(self.value['steps_per_rl_step'])
        if ratio > 0 and self.own_steps >= ratio * self.rl_steps:
            return False            # wait for the learner: keep the share of EA steps
        use_success = pops.success and (not pops.development or self.rng.random() < self.value['success_share'])
        ind = pops.sample_success() if use_success else pops.sample_development()
        if ind is None:
            return False
        source = SUCCESS if use_success else DEVELOPMENT
        result = self.execute(ind, source)
        if result is None:
            return True
        f, success, executed = result
        ind.genes, ind.success = executed, success     # re-instantiated params become the individual's own
        if source == SUCCESS:
            pops.update_success(ind, f)
        else:
            pops.update_development(ind, f)
            pops.promote()
        return True

    def publish_summary(self) -> None:
        s = self.populations.summary()
        msg = PopulationSummary(**s)
        msg.header.stamp = self.get_clock().now().to_msg()
        self.summary_pub.publish(msg)
        self.get_logger().info(
            f'P_s {s["success_size"]} (best {s["success_best"]:.3f}, mean {s["success_mean"]:.3f}) | P_d '
            f'{s["development_size"]} (best {s["development_best"]:.3f}) | rl seen {s["rl_sequences_seen"]} | '
            f'executions {s["executions"]} ({s["instantiations"]} primitives instantiated) | generations {self.populations.generations}')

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
