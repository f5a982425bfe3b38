"""docs/<table>.md and its figures, rendered from the committed records in results/<table>/ alone.

The layout is the paper's: rows of algorithms, a column per task and the average, mean ± std over seeds,
with the paper's own figures below; then whether each task meets the table's goal (goal.py), steps to 90 %
training success and ERLAP's against the others (efficiency.py), the first success, the return curves
(Fig. 4; training success under a sparse reward, Fig. 6), the Eq. 8 proportion (Fig. 7) and one line per cell.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

import efficiency
import goal
import numpy as np
from compare import COLORS, VARIANTS
from erlap_core.cpu import CpuInfo
from erlap_core.experience import MAX_EXECUTION_LENGTH
from erlap_evolver.config import SPARSE_DEFAULTS
from erlap_evolver.operators import KINDS as MUTATION_KINDS

from results import load_grid, read_records, seed_count

ROOT = Path(__file__).resolve().parents[2]
# absorbing_success.yaml set sac.success_reward 0.13 before that became the task's own default
# (Task.success_reward) on the four tasks grid.yaml laid it over; records and runs made with it match the defaults.
DEFAULTS_NOW = {'absorbing_success.yaml': 0.13}


def learner_params_of(made_with: dict) -> list[str]:
    """The names of the params files a record or a run config was made with, besides the defaults."""
    return [Path(p).name for p in made_with.get('learner_params') or [] if Path(p).name not in DEFAULTS_NOW]


def cap_of(made_with: dict) -> int:
    """The cap L a record or a run config was made with (those from before they named it: 150, the only one)."""
    return made_with.get('max_execution_length') or made_with.get('max_length') or MAX_EXECUTION_LENGTH


def success_reward_of(record: dict) -> float:
    """The learner's value of an absorbing success in a record's run (older records: from its params files)."""
    if record.get('success_reward') is not None:
        return record['success_reward']
    return max([DEFAULTS_NOW.get(Path(p).name, 0.0) for p in record.get('learner_params') or []], default=0.0)


def mean_std(values: list[float], digits: int = 1, unit: str = '') -> str:
    a = np.asarray(values, float)
    return f'{a.mean():,.{digits}f} ± {a.std():,.{digits}f}{unit}'


def success_row(variant: str, spec: dict, records: list[dict]) -> str:
    cells, means = [], []
    for task in spec['tasks']:
        rates = [x for _, x in goal.rates_of(records, task, variant)]
        cells.append(f'{mean_std(rates)} ({len(rates)})' if rates else '—')
        if rates:
            means.append(float(np.mean(rates)))
    n = len(spec['tasks'])
    average = '—' if not means else f'{np.mean(means):.2f}' + ('' if len(means) == n else f' ({len(means)} of {n})')
    return f'| {variant} | ' + ' | '.join(cells) + f' | {average} |'


def steps_row(variant: str, spec: dict, records: list[dict]) -> str:
    cells = []
    for task in spec['tasks']:
        runs = [r for r in records if r['task'] == task and r['variant'] == variant]
        reached = [r['to_90'] for r in runs if r['to_90']]
        counted = [p['total_env_steps'] for p in reached if p['total_env_steps']]   # runs before the count: none
        if not runs:
            cells.append('—')
        elif not reached:
            cells.append(f'not reached (0/{len(runs)})')
        else:
            cells.append(f'{mean_std(counted, 0) if counted else "not counted"} ({len(reached)}/{len(runs)})')
    return f'| {variant} | ' + ' | '.join(cells) + ' |'


def first_success(r: dict) -> str:
    """Total env steps when the first successful episode ended, and its source; '?' for records made before
    the audit counted it."""
    if 'first_success' not in r:
        return '?'
    first = r['first_success']
    return f"{first['env_steps']:,} ({first['source']})" if first else 'none'


def first_success_row(variant: str, spec: dict, records: list[dict]) -> str:
    """Per task: total env steps to the first successful episode, mean ± std over the runs that had one
    (had one / runs whose record counts it); '?' where every record predates the count."""
    cells = []
    for task in spec['tasks']:
        every = [r for r in records if r['task'] == task and r['variant'] == variant]
        runs = [r for r in every if 'first_success' in r]
        found = [r['first_success']['env_steps'] for r in runs if r['first_success']]
        if not runs:
            cells.append('?' if every else '—')
        elif not found:
            cells.append(f'none (0/{len(runs)})')
        else:
            cells.append(f'{mean_std(found, 0)} ({len(found)}/{len(runs)})')
    return f'| {variant} | ' + ' | '.join(cells) + ' |'


def cpu_name(cpu: dict | None) -> str:
    """A record's CPU as the cells' table names it: the model name, and its generation where recorded."""
    return CpuInfo.from_record(cpu).name() if cpu else '?'


def cell_line(r: dict) -> str:
    e, steps = r['evaluation'], r['env_steps']
    to90 = f"{r['to_90']['total_env_steps']:,}" if r['to_90'] and r['to_90']['total_env_steps'] else '—'
    sources = ' / '.join(f"{steps.get(s, 0):,}" for s in ('rl', 'p_s', 'p_d'))
    cpu = cpu_name(r.get('cpu'))
    started = r.get('started') or {}
    resumed_on = started.get('commit') not in (None, r['commit'])
    commit = f"{started['commit']}, then {r['commit']}" if resumed_on else r['commit']
    if started.get('cpu') and r.get('cpu') and cpu_name(started['cpu']) != cpu:
        cpu = f"{cpu_name(started['cpu'])}, then {cpu}"
    return (f"| {r['task']} | {r['variant']} | {r['seed']} | {100 * e['success_rate']:.0f} % | {first_success(r)} | "
            f"{to90} | {sources} (total {steps['total']:,}) | {r['wall_minutes']:.0f} min | {commit} | {cpu}, "
            f"{r.get('update_precision') or '?'} |")


README_BEGIN, README_END = '<!-- results: scripts/reproduce renders this table -->', '<!-- results end -->'
SUMMARY_VARIANTS = ('ERLAP', 'MAPLE', 'MAPLE+PER', 'SAC', 'TD3', 'TRAPs')
OPERATORS = ('crossover', *(f'mutation_{kind}' for kind in MUTATION_KINDS))   # the evolver's, as origins name them


def summary_cell(records: list[dict], task: str, variant: str, planned: bool) -> str:
    rates = [x for _, x in goal.rates_of(records, task, variant)]
    return f'{np.mean(rates):.0f} ({len(rates)})' if rates else ('—' if planned else '')


def summary_table(grid: dict, root: Path = ROOT) -> list[str]:
    """Every task of both tables as a row, evaluation success (%) as mean (seeds) per variant: the README's.
    The second to last column holds the other ERLAP variants a table runs on the task (not in the paper)."""
    lines = ['| task | reward | budget (env steps) | ' + ' | '.join(SUMMARY_VARIANTS)
             + " | other ERLAP variants | the paper's ERLAP |", '|---' * (len(SUMMARY_VARIANTS) + 5) + '|']
    for table, spec in grid.items():
        records = read_records(root, table)
        levers = [v for v in spec['variants'] if v not in SUMMARY_VARIANTS and v not in spec['paper']]
        for k, (task, (_, budget)) in enumerate(spec['tasks'].items()):
            cells = [summary_cell(records, task, v, v in spec['variants']) for v in SUMMARY_VARIANTS]
            lever = ', '.join(f'{v}: {c}' for v in levers        # a lever shows where it runs or ran
                              if (c := summary_cell(records, task, v, seed_count(spec, task, v) > 0)))
            lines.append(f"| [{task}](docs/{table}.md) | {spec['reward_mode']} | {budget:,} | " + ' | '.join(cells)
                         + f" | {lever} | {spec['paper']['ERLAP'][k]:g} |")
    return lines


def update_readme(grid: dict, root: Path = ROOT) -> None:
    """Replace the README's results table (between its two markers) with the one the records render."""
    readme = root / 'README.md'
    text = readme.read_text()
    head, rest = text.split(README_BEGIN, 1)
    _, tail = rest.split(README_END, 1)
    readme.write_text(head + README_BEGIN + '\n' + '\n'.join(summary_table(grid, root)) + '\n' + README_END + tail)


class Curves(NamedTuple):
    column: int       # of a record's curve: [total env steps, training success, training return]
    measure: str
    heading: str


def curves_of(spec: dict) -> Curves:
    """What the first figure plots. Under a sparse reward, training success: the task's reward per episode,
    the same for every variant (Fig. 6), where TRAPs' return also holds its LTL reward. Under a dense
    reward, the return (Fig. 4)."""
    if spec['reward_mode'] == 'sparse':
        return Curves(1, 'training success', 'Training success curves (Fig. 6)')
    return Curves(2, 'training return', 'Return curves (Fig. 4)')


def variant_label(variant: str, spec: dict) -> str:
    guided = '--ltl' in VARIANTS.get(variant, ([], 1.0))[0] and curves_of(spec).column == 2
    return f'{variant} (return + LTL reward)' if guided else variant


def figure_series(kind: str, column: int, runs: list[dict]) -> list[np.ndarray]:
    if kind == 'curves':
        return [np.array(r['curve'])[:, [0, column]] for r in runs if r['curve']]
    return [np.array(r['proportion']) for r in runs if r['proportion']]


def plot_variant(ax, kind: str, series: list[np.ndarray], budget: int, color, label: str) -> None:
    if kind == 'curves':          # mean ± std over seeds, where every seed has data
        grid = np.linspace(0, budget, 60)
        ys = np.array([np.interp(grid, s[:, 0], s[:, 1], left=np.nan, right=np.nan) for s in series])
        ok = np.isfinite(ys).all(0)
        m, sd = ys[:, ok].mean(0), ys[:, ok].std(0)
        ax.plot(grid[ok], m, color=color, label=label)
        ax.fill_between(grid[ok], m - sd, m + sd, color=color, alpha=0.2)
        return
    for k, s in enumerate(series):    # one line per seed
        ax.plot(s[:, 0], s[:, 1], color=color, alpha=0.8, label=label if k == 0 else None)


def figures(table: str, spec: dict, records: list[dict], out_dir: Path) -> list[str]:
    """<table>-curves.png (Fig. 4 / 6) and <table>-proportion.png (Fig. 7): one panel per task."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    tasks = list(spec['tasks'])
    cols = min(3, len(tasks))
    rows = -(-len(tasks) // cols)
    column, measure, _ = curves_of(spec)
    names = []
    for kind, ylabel, title in (('curves', f'{measure} (last 100 RL episodes)',
                                 f'{measure} over env steps, mean ± std over seeds'),
                                ('proportion', 'successful / failed experience (Eq. 8)',
                                 'experience proportion in D, one line per seed')):
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
        for ax, task in zip(axes.flat, tasks):
            task_column, budget = spec['tasks'][task]
            for variant in spec['variants']:
                series = figure_series(kind, column, [r for r in records
                                                      if r['task'] == task and r['variant'] == variant])
                if series:
                    plot_variant(ax, kind, series, budget, COLORS.get(variant), variant_label(variant, spec))
            ax.set_title(f'{task_column} ({task})')
            ax.set_xlim(0, budget)
            ax.set_xlabel('total env steps' if kind == 'curves' else 'transitions recorded')
            ax.set_ylabel(ylabel, fontsize=8)
            if ax.has_data():
                ax.legend(fontsize=7)
        for ax in list(axes.flat)[len(tasks):]:
            ax.axis('off')
        fig.suptitle(f'{spec["title"]}: {title}')
        fig.tight_layout()
        name = f'{table}-{kind}.png'
        fig.savefig(out_dir / name, dpi=90)
        plt.close(fig)
        names.append(name)
    return names


def absorbing_line(spec: dict, records: list[dict]) -> list[str]:
    """The tasks whose runs treated a success as absorbing (the task's default success_reward)."""
    values = {r['task']: success_reward_of(r) for r in records}
    tasks = [t for t in spec['tasks'] if values.get(t)]
    if not tasks:
        return []
    return ['', 'A success is absorbing on ' + ', '.join(f'{t} ({values[t]:g})' for t in tasks) + ': the task\'s '
            '`success_reward`, what staying at the goal is worth per primitive to the learner (docs/learner.md).']


def overlays_line(spec: dict) -> list[str]:
    """The params files grid.yaml lays over the learner, each with the tasks it is laid over."""
    by_file: dict[str, list[str]] = {}
    for task, paths in spec.get('learner_params', {}).items():
        for path in paths:
            by_file.setdefault(path, []).append(task)
    if not by_file:
        return []
    return ['', 'Laid over the learner\'s defaults for every variant of a task: ' + '; '.join(
        f'`{path}` on {", ".join(names)}' for path, names in by_file.items()) + '.']


def variants_line(spec: dict, records: list[dict]) -> list[str]:
    """What each row runs: its ``scripts/train`` options (scripts/compare's variants), and the names that
    records ran under before a variant was renamed."""
    defaults = 'the defaults'
    if spec['reward_mode'] == 'sparse':
        defaults += (" (the evolver's under a sparse reward: "
                     + ', '.join(f'`{k}: {str(v).lower()}`' for k, v in SPARSE_DEFAULTS.items()) + ')')

    def options(variant: str) -> str:
        return f'`{" ".join(VARIANTS[variant][0])}`' if VARIANTS[variant][0] else defaults
    lines = ['', 'Each row is `scripts/train` with ' + '; '.join(f'{v}: {options(v)}' for v in spec['variants'])
             + '. Where the evolver runs, the learner takes half of the budget\'s env steps, as in the paper.']
    renamed = sorted({(r['variant'], r['renamed_from']) for r in records if r.get('renamed_from')})
    if renamed:
        lines[-1] += (' Records that ran under an earlier name, with the same options (their `renamed_from`): '
                      + '; '.join(f'{now}\'s as {was}' for now, was in renamed) + '.')
    return lines


def operators_section(spec: dict, records: list[dict]) -> list[str]:
    """Per task, the evolver's offspring of each operator that reached the goal at least once, summed over
    the seeds of every variant that evolves (records from before the count: none)."""
    rows = []
    for task in spec['tasks']:
        counts: dict[str, list[int]] = {}
        seeds = 0
        for r in records:
            if r['task'] == task and r.get('offspring_by_operator'):
                seeds += 1
                for op, c in r['offspring_by_operator'].items():
                    total = counts.setdefault(op, [0, 0])
                    total[0], total[1] = total[0] + c['reached_goal'], total[1] + c['offspring']
        if counts:
            rows.append(f'| {task} | {seeds} | ' + ' | '.join(
                f'{k:,} / {n:,} ({100 * k / n:.0f} %)' if n else '—'
                for k, n in (counts.get(op, [0, 0]) for op in OPERATORS)) + ' |')
    if not rows:
        return []
    return ['', '## Offspring that reached the goal, by operator', '',
            'The evolver\'s offspring of each operator that reached the goal at least once / all it made, summed '
            'over the runs (the audit\'s `offspring_by_operator`).', '',
            '| task | runs | ' + ' | '.join(OPERATORS) + ' |', '|---' * (len(OPERATORS) + 2) + '|', *rows]


def cells_section(table: str, tasks: list[str], records: list[dict], root: Path) -> list[str]:
    """Every record as a row; then the superseded ones, with the learner params they were made with."""
    head = ('| task | variant | seed | evaluation | first success | to 90 % | env steps rl / p_s / p_d | wall | '
            'commit | CPU, update precision |')
    lines = ['', '## Cells', '', 'First success: total env steps when the first episode that reached the goal ended, '
             'and who ran it (from the bag; ? where the record predates that count). To 90 %: total env steps at '
             'which the last 100 RL training episodes first reached 90 % success.', '', head, '|---' * 10 + '|']
    order = {t: k for k, t in enumerate(tasks)}
    lines += [cell_line(r) for r in sorted(records, key=lambda r: (order.get(r['task'], 99), r['variant'], r['seed']))]
    superseded = [json.loads(p.read_text()) for p in sorted((root / 'results' / table).glob('*/superseded/*.json'))]
    if superseded:
        lines += ['', '## Superseded cells', '', 'Made with other learner params, another budget or another cap L '
                  'than the task has now, or before a change to what their variant runs (BENCHMARKS.md says '
                  'which), so outside the tables above; kept as what those settings gave.', '',
                  head + ' learner params | budget | cap L |', '|---' * 13 + '|']
        lines += [cell_line(r)[:-1] + f"| {', '.join(learner_params_of(r) or ['defaults'])} | "
                  f"{r.get('budget_env_steps', 0):,} | {cap_of(r)} |" for r in superseded]
    return lines


def render(table: str, spec: dict, root: Path = ROOT, with_figures: bool = True) -> Path:
    """Write docs/<table>.md (and its two figures) from results/<table>/*/*.json; returns the document."""
    records = read_records(root, table)
    tasks = list(spec['tasks'])
    header = '| algorithm | ' + ' | '.join(spec['tasks'][t][0] for t in tasks) + ' |'
    rule = '|---' * (len(tasks) + 1) + '|'
    lines = [f'# {spec["title"]} on this sim', '',
             f'Rendered by `scripts/reproduce {table} --render` from the {len(records)} records in `results/{table}/` '
             f'(one per finished run; `scripts/reproduce {table}` runs or continues the rest). Success rate (%) of '
             'the 100 deterministic evaluation episodes of each run, mean ± std over seeds (in brackets: seeds with a '
             'record); — : no run yet. The average is over the tasks with records.', '',
             header[:-2] + ' | average |', rule + '---|',
             '| budget (total env steps) | ' + ' | '.join(f'{spec["tasks"][t][1]:,}' for t in tasks) + ' | |']
    lines += [success_row(v, spec, records) for v in spec['variants']]
    lines += variants_line(spec, records) + overlays_line(spec) + absorbing_line(spec, records)
    lines += ['', "The paper's figures (robosuite / its own sim and budgets):", '', header[:-2] + ' | average |',
              rule + '---|']
    lines += [f'| {v} (paper) | ' + ' | '.join(f'{x:g}' for x in xs) + f' | {np.mean(xs):.2f} |'
              for v, xs in spec['paper'].items()]
    lines += goal.section(spec, records)
    lines += ['', '## Steps to 90 % training success', '',
              'Total env steps (the learner\'s and the evolver\'s, counted) at which the last 100 RL training '
              'episodes first reached 90 % success; mean ± std over the seeds that reached it (reached / run).', '',
              header, rule]
    lines += [steps_row(v, spec, records) for v in spec['variants']]
    lines += efficiency.section(spec, records)
    lines += ['', '## First success', '',
              'Total env steps (every source, counted in the bag) when the first episode that reached the goal ended; '
              'mean ± std over the runs that had one (had one / runs whose record counts it; records made before '
              'the audit counted it are left out, ? where all are). Until it, D holds nothing that reached the '
              'goal for P_s or the critic to build on.',
              '', header, rule]
    lines += [first_success_row(v, spec, records) for v in spec['variants']]
    names = figures(table, spec, records, root / 'docs') if with_figures and records else []
    for name, what in zip(names, (curves_of(spec).heading, 'Experience distribution of D (Fig. 7, Eq. 8)')):
        lines += ['', f'## {what}', '', f'![{what}]({name})']
    lines += operators_section(spec, records)
    lines += cells_section(table, tasks, records, root)
    out = root / 'docs' / f'{table}.md'
    out.write_text('\n'.join(lines) + '\n')
    if README_BEGIN in ((root / 'README.md').read_text() if (root / 'README.md').is_file() else ''):
        update_readme(load_grid(root / 'results' / 'grid.yaml'), root)
    return out
