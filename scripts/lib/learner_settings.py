"""The learner settings that default by task (the success lower bound, erlap_learner.sac.DENSE_TASK_DEFAULTS):
those a grid cell runs with today, and those a record or a run was made with, so that a default that changed
since supersedes what it made (grid.current), as evolver_settings does for the evolver's."""

from __future__ import annotations

from pathlib import Path

from compare import VARIANTS
from erlap_learner.sac import SACConfig
from evolver_settings import parse_options
from resume import LEARNER_BEFORE, LEARNER_RESOLVED

from results import read_json


def of_cell(reward_mode: str, task: str, variant: str) -> dict:
    """The settings a cell of ``variant`` runs with today: its options over the task's defaults (none for
    TD3, whose agent has no success lower bound)."""
    given, defaults = vars(parse_options(VARIANTS[variant][0])), SACConfig.defaults(reward_mode, task)
    if given.get('algorithm') == 'td3':
        return {}
    return {k: defaults[k] if given.get(k) is None else given[k] for k in LEARNER_RESOLVED}


def of_made(made_with: dict, variant: str) -> dict:
    """The settings a record (its 'learner') or a run (run_made_with's 'learner') was made with. A record from
    before they were kept had each off unless its train_options turned it on: no task had a default then."""
    if 'learner' in made_with:
        return made_with['learner']
    given = vars(parse_options(made_with.get('train_options', VARIANTS.get(variant, ([],))[0])))
    return {} if given.get('algorithm') == 'td3' else {k: bool(given.get(k)) for k in LEARNER_RESOLVED}


def of_run(run: Path) -> dict | None:
    """What a run's learner resolved them to (learner.json's 'sac'). Before the learner wrote it, what it will
    resolve them to: the options config.json kept, the task's defaults where none was given. None: no run;
    none for TD3."""
    resolved, config = read_json(run / 'learner.json').get('sac'), read_json(run / 'config.json')
    if not resolved and not config:
        return None
    if config.get('algorithm') == 'td3':
        return {}
    if not resolved:
        defaults = SACConfig.defaults(config.get('reward_mode', ''), config.get('task', ''))
        resolved = {k: defaults[k] if config.get(k) is None else config[k] for k in LEARNER_RESOLVED}
    return {k: resolved.get(k, LEARNER_BEFORE[k]) for k in LEARNER_RESOLVED}
