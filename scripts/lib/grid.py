"""scripts/reproduce: the paper's tables as one resumable grid of runs, each leaving a small committed record.

  scripts/reproduce [--jobs 2] [--within 150]   # both tables; --within: only cells whose estimate ends in time
  scripts/reproduce table1 [--tasks lift,stack] [--variants ERLAP,MAPLE] [--seeds 0,1] [--dry-run]
  scripts/reproduce table1 --render             # docs/table1.md and its figures from results/table1/ alone

The grid (tasks with their budgets, variants with their seeds, the paper's figures) is results/grid.yaml.
Every (table, task, variant, seed) cell is a ``scripts/train`` run in runs/<table>/<task>/<variant>-seed<k>;
one that finished leaves results/<table>/<task>/<variant>-seed<k>.json (cell_record.py) and no bag or
checkpoint; every 5 minutes the command says where each running cell stands. Before it starts, it lists
the cells to run with the wall time each should take at the rates of this CPU's records (of other CPUs'
for a learner with none here). Cells that resume go first, then ERLAP's, then the largest budgets. A
cell with a record is done; one stopped part way resumes from its checkpoint; the command can be stopped
at any moment (Ctrl-C or SIGTERM) and run again. A cell that another process runs now (a second
scripts/reproduce, or scripts/train in its run directory, which holds it) is left to it. A record or a
run made with other learner params than grid.yaml now lays over its task, with another cap L than the
task's, or with other evolver or learner settings than its variant resolves to today (a task's own default
rank or success lower bound, say), is superseded: it moves to a superseded/ folder beside it (the
rendered table lists it apart) and the cell runs again. So is a record of another budget; a finished run
of a smaller budget then continues from its checkpoint.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import evolver_settings
import learner_settings
from cell_record import build_record, write_record
from compare import VARIANTS, finished, prepare
from erlap_core.cpu import cpu_info
from erlap_sim.tasks import TASKS
from estimate import budget_of, estimate_minutes, plan, rates, resumed_steps
from render_table import cap_of, learner_params_of, load_grid, render

from results import RunInUse, cell_label, read_episodes, read_json, resumes, run_holder, seed_count, total_env_steps

ROOT = Path(__file__).resolve().parents[2]
TABLES = ('table1', 'table2')
Cell = tuple[str, str, str, int]      # (table, task, variant, seed): a run of the grid


def cells(spec: dict, tasks=None, variants=None, seeds=None) -> list[tuple[str, str, int]]:
    """(task, variant, seed) of a table, tasks in the table's column order."""
    return [(task, variant, seed) for task in spec['tasks'] if not tasks or task in tasks
            for variant in spec['variants'] if not variants or variant in variants
            for seed in range(seed_count(spec, task, variant)) if seeds is None or seed in seeds]


def cell_name(variant: str, seed: int) -> str:
    return f'{variant}-seed{seed}'


# -- running ---------------------------------------------------------------------------------------
def task_options(spec: dict, task: str) -> list[str]:
    """scripts/train options every variant of a task gets: the params files grid.yaml lays over its learner."""
    return [a for path in spec.get('learner_params', {}).get(task, []) for a in ('--learner-params', str(ROOT / path))]


def settings(spec: dict, task: str) -> list[str]:
    """The learner params files grid.yaml lays over ``task``, by file name: what a record or a run must match."""
    return [Path(path).name for path in spec.get('learner_params', {}).get(task, [])]


def supersede(path: Path) -> Path:
    """Move a record or a run directory (with its log) into superseded/ beside it, keeping any moved before."""
    folder = path.parent / 'superseded'
    folder.mkdir(exist_ok=True)
    target, k = folder / path.name, 1
    while target.exists():
        target, k = folder / f'{path.stem}.{k}{path.suffix}', k + 1
    shutil.move(str(path), target)
    log = path.with_name(f'{path.name}.log')
    if log.is_file():
        shutil.move(str(log), target.with_name(f'{target.name}.log'))
    return target


def record_path(table: str, task: str, variant: str, seed: int) -> Path:
    return ROOT / 'results' / table / task / f'{cell_name(variant, seed)}.json'


def run_path(table: str, task: str, variant: str, seed: int) -> Path:
    return ROOT / 'runs' / table / task / cell_name(variant, seed)


def current(made_with: dict, spec: dict, task: str, variant: str) -> bool:
    """A record or a run's config that exists and was made with the learner params grid.yaml lays over its
    task, with the task's cap L, and with the evolver and learner settings the variant's cell resolves to
    today."""
    mode = spec['reward_mode']
    return (bool(made_with) and learner_params_of(made_with) == settings(spec, task)
            and cap_of(made_with) == TASKS[task].max_execution_length
            and evolver_settings.of_made(made_with, mode, variant) == evolver_settings.of_cell(mode, task, variant)
            and learner_settings.of_made(made_with, variant) == learner_settings.of_cell(mode, task, variant))


def run_made_with(run: Path) -> dict:
    """A run's config.json, with what its evolver resolved (evolver.json) where it has one, and what its
    learner resolves (learner_settings.of_run)."""
    config, evolver = read_json(run / 'config.json'), evolver_settings.of_run(run)
    if not config:
        return config
    return config | {'learner': learner_settings.of_run(run)} | ({'evolver': evolver} if evolver else {})


def done(record: dict, spec: dict, task: str) -> bool:
    """A record of grid.yaml's settings and budget for its task: its cell needs no run."""
    return current(record, spec, task, record.get('variant', '')) and \
        record.get('budget_env_steps') == spec['tasks'][task][1]


def learner_rl_steps(spec: dict, task: str, variant: str) -> int:
    """The learner's RL primitives of a cell; ERLAP's evolver runs the rest of the task's budget."""
    return int(spec['tasks'][task][1] * VARIANTS[variant][1])


def supersede_stale(table: str, spec: dict, cell: tuple[str, str, int], dry_run: bool) -> None:
    """Set aside the cell's record and run if they were made with other settings than grid.yaml's now."""
    (task, variant, _), name = cell, cell_label(table, *cell)
    record, run = record_path(table, *cell), run_path(table, *cell)
    for path, made_with, what in ((record, read_json(record), 'record'), (run, run_made_with(run), 'run')):
        if made_with and not current(made_with, spec, task, variant):
            print(f'  {name}: {what} made with other learner params, cap L, evolver or learner settings, '
                  f'{"to be " if dry_run else ""}set aside in superseded/', flush=True)
            if not dry_run:
                supersede(path)


def fit_to_budget(table: str, spec: dict, cell: tuple[str, str, int], dry_run: bool) -> None:
    """After grid.yaml changed a task's budget: set aside the cell's record of the old budget; a finished run
    of a smaller one continues from its checkpoint to the new budget, one of a larger one starts anew."""
    (task, variant, _), name = cell, cell_label(table, *cell)
    record, run = record_path(table, *cell), run_path(table, *cell)
    budget, steps, will = spec['tasks'][task][1], learner_rl_steps(spec, task, variant), 'to be ' if dry_run else ''
    made = read_json(record)
    if made and made.get('budget_env_steps') != budget:
        print(f'  {name}: record of a {made.get("budget_env_steps", 0):,}-step budget, '
              f'{will}set aside in superseded/', flush=True)
        if not dry_run:
            supersede(record)
    config = read_json(run / 'config.json')
    ran = config.get('rl_steps', config.get('steps', 0))        # older runs: steps
    if finished(run) and ran < steps:
        print(f'  {name}: run finished at {ran:,} RL steps, {will}continued to {steps:,}',
              flush=True)
        if not dry_run:
            (run / 'evaluation.json').unlink()      # unfinished, it resumes from its checkpoint
    elif ran > steps:
        print(f'  {name}: run of {ran:,} RL steps, more than {steps:,}, '
              f'{will}set aside in superseded/', flush=True)
        if not dry_run:
            supersede(run)


def train_command(run: Path, spec: dict, task: str, variant: str, seed: int, resume: bool) -> list[str]:
    options = [*VARIANTS[variant][0], *task_options(spec, task)]
    return [sys.executable, str(ROOT / 'scripts/lib/train.py'), '--task', task, '--reward-mode', spec['reward_mode'],
            '--rl-steps', str(learner_rl_steps(spec, task, variant)), '--seed', str(seed), '--run-dir', str(run),
            *(['--resume'] if resume else []), *options]


def progress(run: Path, budget: int, window: int = 100) -> str:
    """Where a running cell stands: total env steps of its budget (counted by the learner), the training
    success of its last ``window`` RL episodes, and the wall time left at the pace of those episodes."""
    rows = read_episodes(run)
    if not rows:
        return 'starting'

    steps, first = total_env_steps(rows[-1]), rows[-window:][0]
    recent = [float(r['success']) for r in rows[-window:]]
    seconds = float(rows[-1].get('wall_s') or 0) - float(first.get('wall_s') or 0)
    pace = steps - total_env_steps(first)
    left = f', ~{(budget - steps) * seconds / pace / 60:.0f} min left' if seconds > 0 and pace > 0 else ''
    return (f'{steps:,} of {budget:,} env steps ({steps / budget:.0%}), training success '
            f'{sum(recent) / len(recent):.0%} over the last {len(recent)} episodes' + (left if steps < budget else ''))


def run_order(grid: dict, cell: Cell) -> tuple[bool, int, int]:
    """Cells that resume first (their work is half done); then by the variant's place in its table (ERLAP's
    rows fill first); then the largest budgets: run two at a time, the long cells start early and the short
    ones fill in, so the last slot frees sooner."""
    return not resumes(run_path(*cell)), list(grid[cell[0]]['variants']).index(cell[2]), -budget_of(grid, cell)


terminated = False


def stop_on_sigterm(signum, frame) -> None:
    global terminated
    terminated = True
    raise KeyboardInterrupt


def start_cell(grid: dict, cell: Cell, domain: int) -> subprocess.Popen | None:
    """Start (or resume) a cell's run on ``domain``, its output appended to the log beside its run directory;
    None where another process runs it now."""
    table, task, variant, seed = cell
    run = run_path(*cell)
    try:
        resume = prepare(run, None)
    except RunInUse as busy:          # started elsewhere since this call planned it
        print(f'== {cell_label(*cell)}: skipped, {busy}', flush=True)
        return None
    run.parent.mkdir(parents=True, exist_ok=True)
    log = run.parent / f'{cell_name(variant, seed)}.log'
    print(f'== {cell_label(*cell)}: {"resumed" if resume else "started"} on ROS domain {domain}'
          f', output in {log}', flush=True)
    with open(log, 'a') as sink:
        return subprocess.Popen(train_command(run, grid[table], task, variant, seed, resume), stdout=sink,
                                stderr=subprocess.STDOUT, env={**os.environ, 'ROS_DOMAIN_ID': str(domain)})


def end_cell(grid: dict, cell: Cell, returncode: int, minutes: float) -> None:
    """A cell's run has exited: the record of a finished run, and its rendered table; or say it failed."""
    table = cell[0]
    run = run_path(*cell)
    if returncode == 0 and finished(run):
        write_record(record_path(*cell), build_record(run, table, grid[table], *cell[1:]))
        print(f'== {cell_label(*cell)}: done in {minutes:.0f} min, record written', flush=True)
        render(table, grid[table], ROOT)
    else:
        print(f'== {cell_label(*cell)}: failed (exit {returncode}); see its log', file=sys.stderr, flush=True)


def next_cell(todo: list, minutes: dict, deadline: float | None, now: float):
    """The first cell to run that fits before ``deadline`` (monotonic s) at its estimated ``minutes``; any
    first cell without a deadline; None where none fits (a cell with no estimate never does)."""
    if deadline is None:
        return todo[0] if todo else None
    return next((c for c in todo if minutes.get(c) is not None and now + 60 * minutes[c] <= deadline), None)


def schedule(todo: list, minutes: dict, jobs: int, within: float) -> list:
    """The cells that --within ``within`` minutes would start, as ``run_grid`` picks them, if every run took
    its estimate: the dry run's forecast."""
    slots, left, chosen = [0.0] * max(jobs, 1), list(todo), []
    while (cell := next_cell(left, minutes, 60 * within, 60 * min(slots))) is not None:
        k = slots.index(min(slots))
        left.remove(cell)
        chosen.append(cell)
        slots[k] += minutes[cell]
    return chosen


def run_grid(grid: dict, todo: list[Cell], jobs: int, base_domain: int, report_every: float = 300.0,
             minutes: dict | None = None, deadline: float | None = None) -> None:
    """Run the cells ``jobs`` at a time on ROS domains of their own; write each record as its run finishes;
    say where each running cell stands every ``report_every`` s. With a ``deadline``, start only cells whose
    estimated ``minutes`` end before it, and stop when no cell left fits."""
    free, running, reported = list(range(base_domain, base_domain + jobs)), {}, time.monotonic()
    try:
        while running or next_cell(todo, minutes or {}, deadline, time.monotonic()):
            while free and (cell := next_cell(todo, minutes or {}, deadline, time.monotonic())):
                todo.remove(cell)
                domain = free.pop(0)
                if (proc := start_cell(grid, cell, domain)) is None:
                    free.insert(0, domain)
                else:
                    running[proc] = (cell, domain, time.monotonic())
            time.sleep(2.0)
            for proc, (cell, domain, t0) in list(running.items()):
                if proc.poll() is not None:
                    del running[proc]
                    free.append(domain)
                    end_cell(grid, cell, proc.returncode, (time.monotonic() - t0) / 60)
            if running and time.monotonic() - reported >= report_every:
                reported = time.monotonic()
                for cell, _, t0 in running.values():
                    print(f'   {cell_label(*cell)}, {(reported - t0) / 60:.0f} min: '
                          f'{progress(run_path(*cell), budget_of(grid, cell))}', flush=True)
    except KeyboardInterrupt:          # each run saves its state and ends
        print('stopping: the runs save their state; the same command continues them', flush=True)
        # a Ctrl-C reached the runs too; a SIGTERM may have reached this process alone (a kill of the
        # process group reached the runs as well, and scripts/train ignores the second stop)
        if terminated:
            for proc in running:
                proc.send_signal(signal.SIGINT)
        for proc in running:
            proc.wait()
        raise
    if todo:
        print(f'== no cell left fits in the time given: {len(todo)} remain, the same command without --within '
              'runs them', flush=True)


def table_todo(table: str, spec: dict, args, cpu: str) -> list[Cell]:
    """The cells of one table that --tasks, --variants and --seeds choose and that have no current record.
    Records and runs of other settings are set aside first; a run that finished but whose record is missing
    (the command was stopped in between) only gets its record."""
    chosen = cells(spec, args.tasks and args.tasks.split(','), args.variants and args.variants.split(','),
                   args.seeds and [int(k) for k in args.seeds.split(',')])
    for cell in list(chosen):         # another grid or scripts/train runs it: not this call's to touch
        if (holder := run_holder(run_path(table, *cell))) is not None:
            print(f'  {cell_label(table, *cell)}: running in process {holder}, left to it', flush=True)
            chosen.remove(cell)
    for cell in chosen:
        supersede_stale(table, spec, cell, args.dry_run)
        fit_to_budget(table, spec, cell, args.dry_run)
    todo = [(table, *c) for c in chosen if not done(read_json(record_path(table, *c)), spec, c[0])]
    for cell in list(todo):
        run, (task, variant) = run_path(*cell), cell[1:3]
        config = run_made_with(run)
        if finished(run) and current(config, spec, task, variant) and config.get('rl_steps') == learner_rl_steps(
                spec, task, variant):
            write_record(record_path(*cell), build_record(run, table, spec, *cell[1:]))
            todo.remove(cell)
    print(f'{table}: {len(chosen) - len(todo)} of {len(chosen)} cells done; {len(todo)} to run '
          f'({cpu})', flush=True)
    return todo


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('tables', nargs='*', metavar='table', help='table1, table2; default: both')
    parser.add_argument('--jobs', type=int, default=2, help='runs at once, on ROS domains $ROS_DOMAIN_ID, +1, ...')
    parser.add_argument('--tasks', help='comma-separated; default: every task of the table')
    parser.add_argument('--variants', help='comma-separated; default: every variant of the table')
    parser.add_argument('--seeds', help="comma-separated, of those the table gives a variant; default: all")
    parser.add_argument('--within', type=float, metavar='MINUTES',
                        help="start only cells whose estimate (this CPU's records) ends within MINUTES from now")
    parser.add_argument('--dry-run', action='store_true', help='say which cells would run, and run none')
    parser.add_argument('--render', action='store_true', help='only render docs/<table>.md from the records')
    args = parser.parse_args(argv)
    if unknown := set(args.tables) - set(TABLES):
        parser.error(f'no table {", ".join(sorted(unknown))}: the tables are {", ".join(TABLES)}')
    tables, grid = args.tables or list(TABLES), load_grid(ROOT / 'results' / 'grid.yaml')
    if args.render:
        for table in tables:
            print(render(table, grid[table], ROOT))
        return 0
    cpu = cpu_info()
    todo = sorted((c for table in tables for c in table_todo(table, grid[table], args, cpu.describe())),
                  key=lambda c: run_order(grid, c))
    started = {c: resumed_steps(run_path(*c)) for c in todo}
    known, basis = rates(ROOT, cpu.record())
    print('\n'.join(plan(grid, todo, known, args.jobs, started, basis)), flush=True)
    minutes = {c: estimate_minutes(c[2], max(budget_of(grid, c) - started[c], 0), known) for c in todo}
    if args.within is not None:
        fit = schedule(todo, minutes, args.jobs, args.within)
        print(f'within {args.within:g} min, {len(fit)} of {len(todo)} cells would start'
              + (': ' + ', '.join(cell_label(*c) for c in fit) if fit else ''), flush=True)
    if args.dry_run or not todo:
        for table in tables:
            render(table, grid[table], ROOT)
        return 0
    signal.signal(signal.SIGTERM, stop_on_sigterm)
    try:
        run_grid(grid, todo, args.jobs, int(os.environ.get('ROS_DOMAIN_ID', '0')), minutes=minutes,
                 deadline=None if args.within is None else time.monotonic() + 60 * args.within)
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main())
