"""scripts/train: sim, learner, evolver and recorder as separate ROS 2 processes, then evaluation, plot and summary.

Leaves a run directory: config.json, logs/, checkpoints/learner.pt, learner.json, populations.json,
evolver.json, episodes.csv, learning_curve.png, evaluation.json/.csv, summary.json and bag/ (the recorder's
MCAP bag with its audit/). ``--resume`` continues a run with the options it started with (resume.py).
A node that exits unexpectedly is restarted (``--max-restarts`` times per node): the learner resumes
from its checkpoint, the evolver reloads its populations, the recorder continues the bag in a new
segment, and the others re-create their sim sessions. Ctrl-C stops every node cleanly (checkpoint and
populations saved), restarts none, and still evaluates what was learned.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import graph
from compare import VARIANTS
from erlap_core.cpu import cpu_info
from erlap_core.experience import LTL_GUIDANCE, TASK_CAP
from erlap_evolver.config import RANKS
from erlap_evolver.frames import GENE_FRAMES
from erlap_sim.env import resolve_cap
from erlap_sim.tasks import TASKS
from resume import ResumeRefused, continue_as_started, given_options

from results import (
    RunInUse,
    git_commit,
    hold_run,
    load_grid,
    plot_learning_curve,
    read_episodes,
    read_json,
    recorded_but_not_in_buffer,
    time_to_success,
)

ROOT = graph.ROOT
ERLAP_NODES = ('sim', 'learner', 'evolver', 'recorder')
OTHER_TASKS_RL_STEPS = 20000     # for a task neither of the paper's tables runs (reach, ...)


class Supervisor:
    """Runs the graph's nodes as processes (logs in ``logs/<name>.log``), restarts one that exits
    unexpectedly up to ``max_restarts`` times, and stops them all cleanly."""

    def __init__(self, nodes: list[graph.NodeSpec], logs: Path, max_restarts: int):
        self.nodes, self.logs, self.max_restarts = nodes, logs, max_restarts
        self.procs: dict[str, subprocess.Popen] = {}
        self.restarts = {n.name: 0 for n in nodes}
        self.events: list[dict] = []
        self.t0 = time.monotonic()

    def start(self, node: graph.NodeSpec) -> None:
        log = open(self.logs / f'{node.name}.log', 'ab')
        self.procs[node.name] = subprocess.Popen(node.command(), stdout=log, stderr=subprocess.STDOUT,
                                                 start_new_session=True, preexec_fn=stop_with_parent)
        # which process is which node, for a user (or a test) who wants to signal one
        (self.logs / 'pids.json').write_text(json.dumps({n: p.pid for n, p in self.procs.items()}) + '\n')

    def start_all(self) -> None:
        for node in self.nodes:
            self.start(node)

    def check(self) -> str | None:
        """'finished' once the learner ran its steps; a reason to stop once a node is past its restarts;
        None while the run goes on (restarting what died)."""
        for node in self.nodes:
            code = self.procs[node.name].poll()
            if code is None:
                continue
            if node.package == 'erlap_learner' and code == 0:
                return 'finished'
            at = round(time.monotonic() - self.t0, 1)
            self.events.append({'node': node.name, 'exit_code': code, 'at_s': at})
            if self.restarts[node.name] >= self.max_restarts:
                return (f'{node.name} exited (code {code}) after {self.restarts[node.name]} restarts; see '
                        f'{self.logs / node.name}.log')
            self.restarts[node.name] += 1
            print(f'  {node.name} exited (code {code}) at {at:.0f} s: restart {self.restarts[node.name]}/'
                  f'{self.max_restarts}', flush=True)
            if node.package == 'erlap_learner':
                node.params['resume'] = True       # continue from its last checkpoint
            self.start(node)
        return None

    def stop_all(self, timeout: float = 30.0) -> None:
        """SIGINT to each in graph order (the learner first, the recorder last), then wait."""
        for node in self.nodes:
            proc = self.procs.get(node.name)
            if proc is None or proc.poll() is not None:
                continue
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def on_stop_signals(handler) -> None:
    """What Ctrl-C (SIGINT) and SIGTERM do: ``signal.default_int_handler`` (raise KeyboardInterrupt; SIGTERM
    stops as cleanly as Ctrl-C, and a shell starts background jobs with SIGINT ignored, where Python then
    installs no handler) or ``signal.SIG_IGN``."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, handler)


def stop_with_parent() -> None:
    """In a node's process before it starts: SIGTERM it (a clean stop) if scripts/train dies, even by kill -9,
    so no node outlives its run and serves the next one's calls."""
    import ctypes
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL('libc.so.6', use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def follow(path: Path, offset: int) -> int:
    """Print the learner's new progress lines."""
    try:
        with open(path, 'rb') as f:
            f.seek(offset)
            for line in f.read().decode(errors='replace').splitlines():
                if '] [learner]:' in line:
                    print('  ' + line.split('] [learner]: ', 1)[1], flush=True)
            return f.tell()
    except FileNotFoundError:
        return offset


def erlap_nodes_running(discovery_s: float = 4.0) -> list[str]:
    """ERLAP nodes already on this ROS domain: a second run there would share their topics and sessions.
    DDS discovery runs in the background and can take seconds on a loaded machine: look until one is found
    or ``discovery_s`` has passed."""
    import rclpy
    rclpy.init()
    try:
        probe = rclpy.create_node('erlap_train_probe')
        deadline, found = time.monotonic() + discovery_s, []
        while not found and time.monotonic() < deadline:
            time.sleep(0.25)
            found = sorted(f'{ns.rstrip("/")}/{name}' for name, ns in probe.get_node_names_and_namespaces()
                           if name in ERLAP_NODES)
        probe.destroy_node()
        return found
    finally:
        rclpy.shutdown()


def table_rl_steps(task: str, reward_mode: str, with_evolver: bool) -> int:
    """The learner's RL primitives in the task's cell of the paper's tables (results/grid.yaml), so that a plain
    ``scripts/train --task stack`` is the table's run: the whole budget of env steps without the evolver, the
    learner's share of it with the evolver (which runs the rest)."""
    budgets = {spec['reward_mode']: spec['tasks'] for spec in load_grid().values()}
    budget = budgets.get(reward_mode.removesuffix(LTL_GUIDANCE), {}).get(task)
    if budget is None:
        return OTHER_TASKS_RL_STEPS
    return int(budget[1] * (VARIANTS['ERLAP'][1] if with_evolver else 1.0))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description='Train ERLAP: sim, learner and evolver nodes, then evaluate.')
    parser.add_argument('--task', default='lift')
    parser.add_argument('--reward-mode', default='dense', help='dense | sparse')
    parser.add_argument('--ltl', action='store_true',
                        help="TRAPs' guidance: the task's LTL formula, progressed, in the observation and the reward "
                             '(reward mode <mode>+ltl)')
    parser.add_argument('--rl-steps', type=int,
                        help="the learner's RL primitives; the evolver's env steps come on top (default: the task's "
                             f"budget in the paper's tables, results/grid.yaml; {OTHER_TASKS_RL_STEPS} elsewhere)")
    parser.add_argument('--minutes', type=float, default=0.0,
                        help='wall-clock budget: stop the nodes after this many minutes (0 = none)')
    parser.add_argument('--learner-params', action='append', default=[], metavar='YAML',
                        help='a params file laid over the learner defaults (repeatable; later files win)')
    parser.add_argument('--evolver-params', action='append', default=[], metavar='YAML',
                        help='a params file laid over the evolver defaults (repeatable)')
    # these three default to the evolver's params (evolver.yaml, then any --evolver-params file; rank and kept
    # successes by reward mode and task, erlap_evolver.config.SPARSE_DEFAULTS and DENSE_TASK_DEFAULTS)
    parser.add_argument('--gene-frame', choices=GENE_FRAMES,
                        help="the evolver's genes: object (relative to the scene elements) or world (the paper's)")
    parser.add_argument('--rank', choices=RANKS,
                        help="what P_s keeps: the fittest (the paper's; dense default), success rate first "
                             "(nut_assembly's dense default), or the fittest with ties broken by novelty or by "
                             "progress along the task's LTL formula (sparse default)")
    parser.add_argument('--keep-instantiated-successes', action=argparse.BooleanOptionalAction,
                        help='an evolver execution whose re-instantiated primitives reached the goal joins P_s as '
                             'the sequence it ran (default: with a sparse reward, not with a dense one)')
    parser.add_argument('--max-length', type=int, default=TASK_CAP,
                        help="cap L on the execution length (default: the task's own)")
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--no-evolver', action='store_true', help='evolution off: the MAPLE-like baseline')
    parser.add_argument('--replay-mode', default='uniform', help='uniform | per (MAPLE+PER)')
    parser.add_argument('--library', default='primitives', help='primitives | atomic (flat SAC)')
    parser.add_argument('--algorithm', help="the learner's agent: sac (default) or td3 (with --library atomic); "
                                            'checked by the learner, which loads torch')
    parser.add_argument('--hold-temperatures', action='store_true',
                        help="SAC's temperatures stay at their initial value until D has a successful transition")
    parser.add_argument('--explore-until-success', action='store_true',
                        help='uniformly random RL primitives, as in the warm-up, until D has a successful transition')
    parser.add_argument('--success-lower-bound', action=argparse.BooleanOptionalAction,
                        help="the critic's target on a successful episode's transitions is at least the discounted "
                             'return that episode got (sac.success_lower_bound; default: on for dense cleanup, '
                             'off elsewhere)')
    parser.add_argument('--self-imitation', type=float, metavar='WEIGHT',
                        help="the actors also imitate, times WEIGHT, the primitives of successful episodes that the "
                             "critic rates above the policy's choice (sac.self_imitation; default 0: off)")
    parser.add_argument('--sims', type=int, choices=(1, 2), default=2,
                        help='sim nodes: 2 = one for the learner, one for the evolver (default)')
    parser.add_argument('--max-restarts', type=int, default=3, help='restarts per node before the run stops')
    parser.add_argument('--eval-episodes', type=int, default=100)
    parser.add_argument('--run-dir', help='default: runs/<task>-<reward mode>-<time>')
    parser.add_argument('--resume', action='store_true',
                        help='continue the run in --run-dir with the options it started with (resume.py)')
    return parser


def parse_args(argv=None) -> argparse.Namespace:
    """The options of a new run, resolved; those of a resume are resolved by resume_as_started."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.resume and not args.run_dir:
        parser.error('--resume needs the --run-dir of the run to continue')
    # absolute, so that config.json names the params files from any directory
    args.learner_params, args.evolver_params = ([str(Path(p).resolve()) for p in files]
                                                for files in (args.learner_params, args.evolver_params))
    if args.ltl and not args.reward_mode.endswith(LTL_GUIDANCE):
        args.reward_mode += LTL_GUIDANCE
    if not args.resume:
        resolve_defaults(args)
    return args


def resume_as_started(args: argparse.Namespace, argv=None) -> None:
    """The run's own options laid over ``args`` (ResumeRefused where one given differs), then resolved."""
    run = Path(args.run_dir)
    config = read_json(run / 'config.json')
    if not config:
        raise ResumeRefused(f'{run} has no config.json: there is no run there to resume')
    given = given_options(build_parser(), argv)
    if 'max_length' in given and config.get('task') in TASKS:   # compared as resolved, as config.json has it
        args.max_length = resolve_cap(config['task'], args.max_length)
    for note in continue_as_started(args, given, config, read_json(run / 'evolver.json'),
                                    read_json(run / 'learner.json')):
        print(f'resume: {note}', flush=True)
    resolve_defaults(args)


def resolve_defaults(args: argparse.Namespace) -> None:
    if args.rl_steps is None:
        args.rl_steps = table_rl_steps(args.task, args.reward_mode, with_evolver=not args.no_evolver)
    if args.task in TASKS:         # config.json names the cap the run had (an unknown task: the sim says so)
        args.max_length = resolve_cap(args.task, args.max_length)


def run_graph(args, run: Path) -> list[graph.NodeSpec]:
    nodes = graph.training(run, args.task, args.reward_mode, args.library, args.rl_steps, args.seed,
                           with_evolver=not args.no_evolver, sims=args.sims, max_length=args.max_length,
                           replay_mode=args.replay_mode, resume=args.resume,
                           learner_params=[Path(p) for p in args.learner_params],
                           evolver_params=[Path(p) for p in args.evolver_params])
    for node in nodes:
        if node.package == 'erlap_learner':
            node.params.update({name: value for name, value in (
                ('algorithm', args.algorithm), ('hold_temperatures_until_success', args.hold_temperatures),
                ('warmup_until_success', args.explore_until_success)) if value})
            if args.success_lower_bound is not None:      # else the task's default (erlap_learner.sac)
                node.params['sac.success_lower_bound'] = args.success_lower_bound
            if args.self_imitation is not None:
                node.params['sac.self_imitation'] = args.self_imitation
        if node.package == 'erlap_evolver':
            node.params.update({name: value for name, value in (
                ('gene_frame', args.gene_frame), ('rank', args.rank),
                ('keep_instantiated_successes', args.keep_instantiated_successes)) if value is not None})
    return nodes


def supervise(supervisor: Supervisor, logs: Path, minutes: float) -> tuple[bool, str]:
    """Follow the run until the learner finishes, the budget ends, a node is past its restarts or Ctrl-C.
    Returns (interrupted, why it ended)."""
    on_stop_signals(signal.default_int_handler)
    offset = 0
    try:
        while True:
            time.sleep(1.0)
            offset = follow(logs / 'learner.log', offset)
            if minutes and time.monotonic() - supervisor.t0 > 60 * minutes:
                return False, f'wall-clock budget of {minutes:g} min reached'
            ended = supervisor.check()
            if ended:
                return False, ended
    except KeyboardInterrupt:
        # until the nodes have stopped, a second signal is ignored: ``kill`` of the whole process group, or
        # a grid that passes its stop on, sends one, and it would cut the clean stop short of the summary
        on_stop_signals(signal.SIG_IGN)
        print('\nstopping: the learner saves its checkpoint, the evolver its populations', flush=True)
        return True, 'interrupted'
    finally:
        follow(logs / 'learner.log', offset)


def run_minutes(earlier: float, part_s: float, episodes: list[dict]) -> float:
    """A run's wall time over all its parts: the earlier parts' summaries plus this part, or the learner's
    own training clock (episodes.csv, carried over resumes) where that is more, as when a part was killed
    before it wrote a summary."""
    trained = float(episodes[-1]['wall_s']) / 60 if episodes else 0.0
    return round(max(earlier + part_s / 60, trained), 2)


def finish(args, run: Path, supervisor: Supervisor, interrupted: bool, ended: str, wall: float) -> int:
    """Evaluate, plot, audit the bag, write summary.json and print the summary."""
    checkpoint = run / 'checkpoints' / 'learner.pt'
    if not checkpoint.is_file():
        print(f'no checkpoint was written; see {run / "logs"}/learner.log', file=sys.stderr)
        return 1
    curve = plot_learning_curve(run)
    evaluate = subprocess.run([str(ROOT / 'scripts' / 'evaluate'), str(checkpoint), '--episodes',
                               str(args.eval_episodes), '--out', str(run)])
    if evaluate.returncode != 0:
        return evaluate.returncode
    result = json.loads((run / 'evaluation.json').read_text())
    subprocess.run([str(ROOT / 'scripts' / 'audit_bag'), str(run / 'bag')])
    episodes = read_episodes(run)
    reached = time_to_success(episodes)
    learner = read_json(run / 'learner.json')     # what the learner computed with, as it resolved it
    earlier = read_json(run / 'summary.json').get('wall_minutes', 0.0) if args.resume else 0.0
    summary = {'wall_minutes': run_minutes(earlier, wall, episodes), 'interrupted': interrupted, 'ended': ended,
               'evaluation': result, 'training_success_reached': reached,
               'cpu': learner.get('cpu', cpu_info().record()), 'update_precision': learner.get('update_precision'),
               'restarts': supervisor.restarts, 'restart_events': supervisor.events,
               'recorded_but_not_in_D': recorded_but_not_in_buffer(run)}
    (run / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    milestones = ', '.join(f'{float(level):.0%} at {r["rl_steps"]} RL steps / {r["minutes"]:.1f} min' if r
                           else f'{float(level):.0%} not reached' for level, r in reached.items())
    restarted = ', '.join(f'{name} {n}' for name, n in supervisor.restarts.items() if n) or 'none'
    print(f'\nsummary: {args.task} ({args.reward_mode}), {"ERLAP" if not args.no_evolver else "evolution off"}, '
          f'{result["rl_steps"]} RL steps in {wall / 60:.1f} min{" (interrupted)" if interrupted else ""}\n'
          f'  evaluation success rate {100 * result["success_rate"]:.1f}% over {result["episodes"]} episodes, '
          f'return {result["return_mean"]:.3f} ± {result["return_std"]:.3f}\n'
          f'  training success (last 100 RL episodes): {milestones}\n'
          f'  restarts: {restarted}\n'
          f'  learning curve {curve}\n  experience audit {run / "bag" / "audit"}\n  run directory {run}')
    return 0


def main(argv=None) -> int:
    args = parse_args(argv)
    running = erlap_nodes_running()
    if running:
        domain = os.environ.get('ROS_DOMAIN_ID', '0')
        print(f'another ERLAP run is on ROS domain {domain} ({", ".join(running)}): this one would share its '
              f'topics. Stop it, or give this run a domain of its own: ROS_DOMAIN_ID=<1-101> scripts/train ...',
              file=sys.stderr)
        return 2
    run = Path(args.run_dir or ROOT / 'runs' / f'{args.task}-{args.reward_mode}-{time.strftime("%Y%m%d-%H%M%S")}')
    try:
        lock = hold_run(run)      # another scripts/train or a grid's clean-up keeps off the run until it ends
    except RunInUse as busy:
        print(busy, file=sys.stderr)
        return 2
    with lock:
        if args.resume:
            try:
                resume_as_started(args, argv)
            except ResumeRefused as refused:
                print(refused, file=sys.stderr)
                return 2
        return train_in(run, args)


def train_in(run: Path, args) -> int:
    """The run itself: its config, its nodes until they end, then evaluation and summary."""
    logs = run / 'logs'
    logs.mkdir(parents=True, exist_ok=True)
    record = {**vars(args), 'commit': git_commit(ROOT), 'cpu': cpu_info().record()}
    if args.resume and (run / 'config.json').is_file():      # a resumed run keeps what it started on
        old = read_json(run / 'config.json')
        record['started'] = old.get('started') or {k: old.get(k) for k in ('commit', 'cpu')}
    (run / 'config.json').write_text(json.dumps(record, indent=2) + '\n')
    supervisor = Supervisor(run_graph(args, run), logs, args.max_restarts)
    supervisor.start_all()
    print(f'run directory {run}\nnodes: {", ".join(n.name for n in supervisor.nodes)} (logs in {logs})', flush=True)
    interrupted, ended = supervise(supervisor, logs, args.minutes)
    if not interrupted and ended != 'finished':
        print(ended, file=sys.stderr if 'exited' in ended else sys.stdout, flush=True)
    on_stop_signals(signal.SIG_IGN)               # the stop ends in at most 30 s a node
    supervisor.stop_all()
    on_stop_signals(signal.default_int_handler)   # Ctrl-C may cut the evaluation short
    return finish(args, run, supervisor, interrupted, ended, time.monotonic() - supervisor.t0)


if __name__ == '__main__':
    sys.exit(main())
