"""How long the grid's cells still to run should take: each variant's rate of total env steps per wall
minute over the committed records made on this CPU (on the other CPUs, for a library with none made here),
applied to what each cell has left."""

from __future__ import annotations

from pathlib import Path

from compare import VARIANTS

from results import cell_label, read_episodes, read_records, resumes, total_env_steps


def flat(variant: str) -> bool:
    """A variant of the flat library (SAC, TD3), whose update costs ~3x less than the primitives' learner."""
    return 'atomic' in VARIANTS.get(variant, ([], 0))[0]


def rate_by_variant(records: list[dict]) -> dict[str, float]:
    steps, minutes = {}, {}
    for record in records:
        variant = record['variant']
        steps[variant] = steps.get(variant, 0) + record['env_steps']['total']
        minutes[variant] = minutes.get(variant, 0.0) + record['wall_minutes']
    return {v: steps[v] / minutes[v] for v in steps}


def rates(root: Path, cpu: dict) -> tuple[dict[str, float], str]:
    """Total env steps per wall minute of each variant over its committed records (both tables), and whose
    records they are. Records made on ``cpu`` (a CpuInfo.record(): model, flags and generation, since two
    CPUs of one model name and flags can differ 2x in the learner's update) come first; where none names
    this generation, those of its model name and flags that name no generation (made before records did).
    A library (flat or primitives) with no record on this CPU takes its variants' rates on the other CPUs.
    The grid ran most of them two at a time."""
    records = [r for r in read_records(root) if r.get('wall_minutes')]
    known, here = rate_by_variant([r for r in records if r.get('cpu') == cpu]), "this CPU's records"
    if not known and 'generation' in cpu:
        unnamed = {k: v for k, v in cpu.items() if k != 'generation'}
        known = rate_by_variant([r for r in records if r.get('cpu') == unnamed])
        here = "the records of this CPU's model name and flags, which do not name its generation"
    if not known:
        return rate_by_variant(records), 'the records of other CPUs (none was made on this one)'
    libraries_here = {flat(v) for v in known}
    borrowed = {v: x for v, x in rate_by_variant(records).items() if flat(v) not in libraries_here}
    basis = here + (f" ({', '.join(sorted(borrowed))}: other CPUs')" if borrowed else '')
    return {**known, **borrowed}, basis


def estimate_minutes(variant: str, budget: int, known: dict[str, float]) -> float | None:
    """A cell's wall minutes at its variant's rate, else at the mean rate of the variants of its library
    (flat or primitives: the update's cost differs ~3x); None where no record tells."""
    alike = [r for v, r in known.items() if v in VARIANTS and flat(v) == flat(variant)]
    rate = known.get(variant) or (sum(alike) / len(alike) if alike else None)
    return budget / rate if rate else None


def budget_of(grid: dict, cell: tuple[str, str, str, int]) -> int:
    """A (table, task, variant, seed) cell's total env steps: its task's budget in its table."""
    return grid[cell[0]]['tasks'][cell[1]][1]


def resumed_steps(run: Path) -> int:
    """Total env steps a stopped cell already holds (0 where it starts afresh): a resume runs only the rest."""
    if not resumes(run):
        return 0
    rows = read_episodes(run)
    return total_env_steps(rows[-1]) if rows else 0


def plan(grid: dict, todo: list[tuple[str, str, str, int]], known: dict[str, float], jobs: int,
         started: dict | None = None, basis: str = "this CPU's records") -> list[str]:
    """A line per (table, task, variant, seed) cell to run with its budget and estimated wall time, and the
    total. ``started`` gives the env steps a resuming cell already holds; its estimate covers the rest.
    ``basis`` says whose rates."""
    lines, total, unknown = [], 0.0, 0
    for cell in todo:
        budget = budget_of(grid, cell)
        held = (started or {}).get(cell, 0)
        minutes = estimate_minutes(cell[2], max(budget - held, 0), known)
        total, unknown = total + (minutes or 0.0), unknown + (minutes is None)
        lines.append(f'  {cell_label(*cell)}: {budget:,} env steps'
                     + (f' (resumes at {held:,})' if held else '')
                     + (f', ~{minutes:.0f} min' if minutes is not None else ''))
    if todo:
        lines.append(f'about {total / 60:.1f} h of runs, {total / 60 / max(jobs, 1):.1f} h at {jobs} at once, at the '
                     f'rates of {basis}' + (f'; {unknown} of the cells with no rate yet' if unknown else ''))
    return lines
