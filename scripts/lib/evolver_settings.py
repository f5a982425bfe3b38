"""The evolver settings that default by reward mode and by task (gene frame, rank, kept successes): those a
grid cell runs with today, and those a record or a run was made with, so that a default that changed since
supersedes what it made (grid.current)."""

from __future__ import annotations

import argparse
from pathlib import Path

from compare import VARIANTS
from erlap_evolver.config import EvolverConfig
from resume import EVOLVER_RESOLVED
from train import build_parser

from results import read_json


def parse_options(options: list[str]) -> argparse.Namespace:
    """scripts/train ``options`` as its own parser reads them; None where an evolver option is not given."""
    return build_parser().parse_known_args(options)[0]


def resolve(given: dict, reward_mode: str, task: str) -> dict:
    """What the evolver node makes of ``given`` (None: not given) on ``task`` under ``reward_mode``."""
    defaults = EvolverConfig.defaults(reward_mode, task)
    return {k: defaults[k] if given.get(k) is None else given[k] for k in EVOLVER_RESOLVED}


def of_cell(reward_mode: str, task: str, variant: str) -> dict | None:
    """The settings a cell of ``variant`` runs with today; None for a variant with evolution off."""
    args = parse_options(VARIANTS[variant][0])
    return None if args.no_evolver else resolve(vars(args), reward_mode, task)


def of_made(made_with: dict, reward_mode: str, variant: str) -> dict | None:
    """The settings a record (its 'evolver') or a run (its evolver.json, as 'evolver') of ``variant`` was made
    with. One from before they were kept: the variant's today, without a task's own defaults, which came
    later (what earlier changes of a variant or of a reward mode's defaults made stale was set aside then)."""
    if 'evolver' in made_with:
        return made_with['evolver']
    return of_cell(reward_mode, '', variant)


def of_run(run: Path) -> dict | None:
    """What a run's evolver resolved them to (its evolver.json); None where it has none: evolution off, or
    a run that started before evolver.json existed."""
    resolved = read_json(run / 'evolver.json').get('parameters')
    return {k: resolved[k] for k in EVOLVER_RESOLVED} if resolved else None
