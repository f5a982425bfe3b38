"""A resumed run continues as it started.

``scripts/train --resume --run-dir R`` takes the options that define the run from R/config.json, and the
evolver's mode-dependent ones from R/evolver.json (what the node resolved them to when the run started), so a
default that changed since then does not change the run. An option given again must agree with the run's;
one that differs is refused, since a run of two configurations would measure neither. What only this part
of the run needs (its wall-clock budget, restarts, evaluation episodes) is taken as given, and so is
``--rl-steps``: a larger one continues a finished run to a larger budget.
"""

from __future__ import annotations

import argparse
from pathlib import Path

# the options whose value is the run's (config.json holds them as the run resolved them)
RUN_OPTIONS = ('task', 'reward_mode', 'ltl', 'learner_params', 'evolver_params', 'gene_frame', 'rank',
               'keep_instantiated_successes', 'max_length', 'seed', 'no_evolver', 'replay_mode', 'library',
               'algorithm', 'hold_temperatures', 'explore_until_success', 'success_lower_bound', 'sims')
# left to the evolver node's parameters when not given (None); evolver.json says what it made of them
EVOLVER_RESOLVED = ('gene_frame', 'rank', 'keep_instantiated_successes')
# and to the learner's SAC parameters (sac.<name>), as learner.json's 'sac' records them
LEARNER_RESOLVED = ('success_lower_bound',)
# what a learner.json from before one of them existed means: the learner ran without it (each is a switch)
LEARNER_BEFORE = dict.fromkeys(LEARNER_RESOLVED, False)
NEGATABLE = ('keep_instantiated_successes', 'success_lower_bound')        # their --no- forms are options too


class ResumeRefused(ValueError):
    """A resume that cannot continue its run: none there, or options given that differ from the run's."""


def given_options(parser: argparse.ArgumentParser, argv: list[str] | None) -> set[str]:
    """The options (by dest) that the command line states, whatever their value. ``parser`` is a fresh
    copy of the command's parser, whose defaults this drops: an option not given is then absent."""
    for action in parser._actions:      # not set_defaults: its parser-level defaults would be filled in
        action.default = argparse.SUPPRESS
    return set(vars(parser.parse_args(argv)))


def flag(dest: str, value) -> str:
    """An option as the command line gives it ('' where it is a flag not given), to name it in a message."""
    name = '--' + dest.replace('_', '-')
    if isinstance(value, bool):
        return name if value else (f'--no-{name[2:]}' if dest in NEGATABLE else '')
    if isinstance(value, list):
        return ' '.join(f'{name} {v}' for v in value)
    return f'{name} {value}'


def started_with(dest: str, value) -> str:
    return f'it started with {flag(dest, value)}' if flag(dest, value) else f'it started without {flag(dest, True)}'


def same(dest: str, given, started) -> bool:
    """Params files match by name (a run names them by absolute path, which differs between checkouts)."""
    if dest.endswith('_params'):
        return [Path(p).name for p in given] == [Path(p).name for p in started]
    return given == started


def continue_as_started(args: argparse.Namespace, given: set[str], config: dict, evolver: dict,
                        learner: dict | None = None) -> list[str]:
    """Lay the run's options over ``args`` (in place). Raises ResumeRefused naming every option given with
    another value than the run's; returns what the resume should tell the user."""
    started = {dest: config[dest] for dest in RUN_OPTIONS if dest in config}
    conflicts = [f'{flag(dest, getattr(args, dest))} ({started_with(dest, value)})'
                 for dest, value in started.items()
                 if dest in given and value is not None and not same(dest, getattr(args, dest), value)]
    if conflicts:
        raise ResumeRefused(f'{args.run_dir} cannot continue with {"; ".join(conflicts)}. Drop these options '
                             'to continue the run as it started, or start a new run in another --run-dir.')
    for dest, value in started.items():
        if dest not in given:
            setattr(args, dest, value)
    if 'rl_steps' not in given and config.get('rl_steps'):
        args.rl_steps = config['rl_steps']
    notes = []
    sac = (learner or {}).get('sac')
    sac = {**LEARNER_BEFORE, **sac} if sac else {}
    for node, resolved, names, off in (('evolver', evolver.get('parameters', {}), EVOLVER_RESOLVED, args.no_evolver),
                                       ('learner', sac, LEARNER_RESOLVED, False)):
        missing = [dest.replace('_', ' ') for dest in names if pin(args, dest, resolved) and not off]
        if missing:
            notes.append(f'the run does not record its {node}\'s {", ".join(missing)} (it started before '
                         f"{node}.json existed): they take the {node}'s defaults of today's code")
    return notes


def pin(args: argparse.Namespace, dest: str, resolved: dict) -> bool:
    """Set an option not given (None) to what the node resolved it to when the run started (today's default
    may be another); True where that is unknown too."""
    if getattr(args, dest) is not None:
        return False
    if dest in resolved:
        setattr(args, dest, resolved[dest])
        return False
    return True

