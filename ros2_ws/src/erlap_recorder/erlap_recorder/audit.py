"""Audit a bag: what experience the learner saw (paper Fig. 7, Eq. 8), streamed with bounded memory.

    ros2 run erlap_recorder audit_bag <bag> [--out DIR] [--every 500]      (or scripts/audit_bag)

Reads any rosbag2 bag holding ERLAP topics (this project's recorder, every segment of it, or ``ros2 bag
record``), taking the message definitions from the bag itself, and writes to DIR (default <bag>/audit):
  proportion.csv / proportion.png  successful / failed experience over transitions (Eq. 8), per source
  types.csv / types.png            share of each primitive type per window of transitions
  fitness.csv / fitness.png        RL episode fitness, and P_s / P_d fitness from population summaries
  successes.csv / successes.png    every sequence that reached the goal at least once: who found it, how
                                   often it ran again and how often it succeeded then (does a success carry?)
  summary.json                     totals; episodes per source by how they ended (goal, lost: an object
                                   off the table, truncated: the cap L or the sequence's end); the first
                                   successful episode (transitions recorded when it ended, and its source);
                                   and per evolution operator its offspring and how many of them reached
                                   the goal (the evolver's last population summary)
A transition is successful experience when its episode reached the goal; until the bag holds more
transitions than the replay buffer's capacity, these counts are exactly D's content.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from erlap_core.experience import SOURCE_RL, SOURCES, sequence_of
from erlap_msgs.msg import Primitive

from .bag import read_messages

TYPE_NAMES = {Primitive.REACH: 'reach', Primitive.GRASP: 'grasp', Primitive.RELEASE: 'release', Primitive.OPEN: 'open',
              Primitive.MICRO_MOVE: 'micro_move', Primitive.ATOMIC: 'atomic'}


class Run(NamedTuple):
    """One episode of a sequence: the transitions recorded when it ended, whether it reached the goal, who
    ran it, its return (under a dense reward, the fitness the populations rank it by) and its primitives."""
    at: int
    success: bool
    source: str
    ret: float
    primitives: int


@dataclass
class SequenceTally:
    """The episodes of one primitive sequence: an RL episode's and its executions from P_s / P_d, or an
    offspring's executions, in the order they ended."""
    runs: list[Run] = field(default_factory=list)

    @property
    def found_by(self) -> str:
        """The source of its first episode."""
        return self.runs[0].source

    @property
    def rl_success(self) -> bool:
        """Its first episode was an RL episode that reached the goal."""
        return self.found_by == SOURCE_RL and self.runs[0].success

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.runs)

    def row(self, name: str) -> dict:
        again = self.runs[1:]
        first = next(r for r in self.runs if r.success)
        return {'sequence': name, 'found_by': self.found_by, 'first_at': self.runs[0].at, 'episodes': len(self.runs),
                'successes': self.successes, 'runs_after_first': len(again),
                'successes_after_first': sum(r.success for r in again),
                'first_success_return': round(first.ret, 4), 'first_success_primitives': first.primitives}


ENDINGS = ('goal', 'lost', 'truncated')     # the evaluation's words, truncated for its cap: a sequence ends too


def ending(msg) -> str:
    """How an episode's last transition ended it: the goal, an object lost (terminal without success), or
    the cap L or the sequence's end (truncated)."""
    return 'goal' if msg.success else 'lost' if msg.terminal else 'truncated'


class ExperienceAudit:
    def __init__(self, every: int = 500):
        self.every = every
        self.transitions = 0
        self.by_source = Counter()
        self.successful = Counter()            # per source, transitions of successful episodes
        self.open = defaultdict(Counter)       # episode id -> transitions per source, until its end
        self.open_return = defaultdict(float)  # episode id -> reward summed so far
        self.rows: list[dict] = []
        self.type_window = Counter()
        self.type_rows: list[dict] = []
        self.fitness_rows: list[dict] = []
        self.population_rows: list[dict] = []
        self.sequences: dict[str, SequenceTally] = {}
        self.operators: dict[str, dict] = {}   # the evolver's last count of offspring per operator
        self.first_success: dict | None = None  # under a sparse reward, what every later success waits on
        self.ended = defaultdict(Counter)      # per source, episodes by how they ended (ENDINGS)

    def transition(self, msg) -> None:
        self.transitions += 1
        self.by_source[msg.source] += 1
        self.open[msg.episode_id][msg.source] += 1
        self.open_return[msg.episode_id] += msg.reward
        self.type_window[TYPE_NAMES.get(msg.primitive.type, str(msg.primitive.type))] += 1
        if msg.terminal or msg.truncated:
            counts, ret = self.open.pop(msg.episode_id), self.open_return.pop(msg.episode_id)
            self.ended[msg.source][ending(msg)] += 1
            if msg.success:
                self.successful.update(counts)
                if self.first_success is None:
                    self.first_success = {'env_steps': self.transitions, 'source': msg.source}
            tally = self.sequences.setdefault(sequence_of(msg.episode_id), SequenceTally())
            tally.runs.append(Run(self.transitions, bool(msg.success), msg.source, ret, sum(counts.values())))
        if self.transitions % self.every == 0:
            self.sample()

    def sample(self) -> None:
        ok, total = sum(self.successful.values()), sum(self.by_source.values())
        row = {'transitions': self.transitions, 'successful': ok, 'failed': total - ok,
               'proportion': ok / (total - ok) if total > ok else float('inf')}
        for s in SOURCES:
            row[f'{s}'] = self.by_source[s]
            row[f'{s}_successful'] = self.successful[s]
            failed = self.by_source[s] - self.successful[s]
            row[f'{s}_proportion'] = self.successful[s] / failed if failed else float('nan')
        self.rows.append(row)
        n = sum(self.type_window.values())
        self.type_rows.append({'transitions': self.transitions,
                               **{name: self.type_window[name] / n for name in TYPE_NAMES.values()}})
        self.type_window.clear()

    def success_rows(self) -> list[dict]:
        """One row per sequence that reached the goal at least once, in the order they first ran."""
        return sorted((t.row(name) for name, t in self.sequences.items() if t.successes),
                      key=lambda r: r['first_at'])

    def summary(self) -> dict:
        """summary.json: the totals, how episodes ended, the first success, what carried, the operators."""
        ok = sum(self.successful.values())
        return {'transitions': self.transitions, 'by_source': dict(self.by_source),
                'successful': ok, 'failed': self.transitions - ok,
                'successful_by_source': dict(self.successful), 'rl_episodes': len(self.fitness_rows),
                'population_summaries': len(self.population_rows), 'open_episodes': len(self.open),
                'episodes_ended': {src: {e: self.ended[src][e] for e in ENDINGS} for src in SOURCES if self.ended[src]},
                'first_success': self.first_success, **self.success_summary(),
                'offspring_by_operator': self.operators}

    def success_summary(self) -> dict:
        rows = self.success_rows()
        found_by_rl = [r for r in rows if self.sequences[r['sequence']].rl_success]
        # an RL success that never ran again was not kept by P_s (or left it before it was sampled): under
        # a dense reward, a success late in the horizon L can score less than sequences that hold short of it
        return {'successful_sequences': len(rows), 'rl_successes': len(found_by_rl),
                'rl_success_reruns': sum(r['runs_after_first'] for r in found_by_rl),
                'rl_success_rerun_successes': sum(r['successes_after_first'] for r in found_by_rl),
                'rl_successes_never_rerun': sum(r['runs_after_first'] == 0 for r in found_by_rl)}

    def sequence(self, msg) -> None:
        self.fitness_rows.append({'transitions': self.transitions, 'episode': msg.id, 'origin': msg.origin,
                                  'fitness': msg.fitness, 'success': int(msg.success)})

    def population(self, msg) -> None:
        self.population_rows.append({'transitions': self.transitions, 'success_best': msg.success_best,
                                     'success_mean': msg.success_mean, 'development_best': msg.development_best,
                                     'success_size': msg.success_size, 'development_size': msg.development_size,
                                     # bags recorded before the evolver counted lineages: None
                                     'success_lineages': getattr(msg, 'success_lineages', None)})
        operators = getattr(msg, 'operators', [])       # bags recorded before the evolver counted them: none
        if operators:
            self.operators = {o: {'offspring': int(n), 'reached_goal': int(k)}
                              for o, n, k in zip(operators, msg.offspring, msg.successful_offspring)}


def read(bag: Path, audit: ExperienceAudit) -> None:
    handlers = {'erlap_msgs/msg/Transition': audit.transition, 'erlap_msgs/msg/PrimitiveSequence': audit.sequence,
                'erlap_msgs/msg/PopulationSummary': audit.population}
    for msgtype, msg in read_messages(bag, handlers):
        handlers[msgtype](msg)
    if audit.transitions % audit.every:
        audit.sample()


def write_csv(path: Path, rows: list[dict]) -> None:
    with open(path, 'w', newline='') as f:
        if rows:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


def plots(audit: ExperienceAudit, out: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    x = [r['transitions'] for r in audit.rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(x, [r['proportion'] for r in audit.rows], color='black', label='all sources')
    for s, color in zip(SOURCES, ('tab:blue', 'tab:green', 'tab:orange')):
        ax.plot(x, [r[f'{s}_proportion'] for r in audit.rows], color=color, label=s, alpha=0.8)
    ax.set_xlabel('transitions recorded')
    ax.set_ylabel('successful / failed experience (Eq. 8)')
    ax.set_title('experience distribution')
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / 'proportion.png', dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    tx = [r['transitions'] for r in audit.type_rows]
    names = [n for n in TYPE_NAMES.values() if any(r[n] for r in audit.type_rows)]
    if names:
        ax.stackplot(tx, *[[r[n] for r in audit.type_rows] for n in names], labels=names)
    ax.set_xlabel('transitions recorded')
    ax.set_ylabel(f'share per window of {audit.every}')
    ax.set_ylim(0, 1)
    ax.set_title('primitive types used')
    ax.legend(loc='upper right', fontsize='small')
    fig.tight_layout()
    fig.savefig(out / 'types.png', dpi=110)
    plt.close(fig)

    plot_fitness(audit, out, plt)
    plot_successes(audit, out, plt)


def plot_fitness(audit: ExperienceAudit, out: Path, plt) -> None:
    """RL episodes' fitness and the populations', and how many RL sequences P_s descends from."""
    import numpy as np
    fig, ax = plt.subplots(figsize=(7, 4))
    if audit.fitness_rows:
        f = np.array([r['fitness'] for r in audit.fitness_rows])
        fx = np.array([r['transitions'] for r in audit.fitness_rows])
        ax.plot(fx, f, '.', ms=2, alpha=0.3, color='tab:blue', label='RL episode fitness')
        w = max(1, min(50, len(f) // 5))
        ax.plot(fx[w - 1:], np.convolve(f, np.ones(w) / w, 'valid'), color='tab:blue')
    if audit.population_rows:
        px = [r['transitions'] for r in audit.population_rows]
        ax.plot(px, [r['success_best'] for r in audit.population_rows], color='tab:green', label='P_s best')
        ax.plot(px, [r['success_mean'] for r in audit.population_rows], '--', color='tab:green', label='P_s mean')
        ax.plot(px, [r['development_best'] for r in audit.population_rows], color='tab:orange', label='P_d best')
    ax.set_xlabel('transitions recorded')
    ax.set_ylabel('fitness (accumulated reward)')
    ax.set_title('fitness over training')
    ax.legend(fontsize='small', loc='upper left')
    lineages = [(r['transitions'], r['success_lineages']) for r in audit.population_rows
                if r['success_lineages'] is not None]
    if lineages:     # where P_s narrows to one RL sequence's offspring, its search has stopped widening
        right = ax.twinx()
        right.step(*zip(*lineages), where='post', color='tab:purple', alpha=0.6, lw=1, label='P_s lineages')
        right.set_ylabel('RL sequences P_s descends from')
        right.set_ylim(0, max(n for _, n in lineages) + 1)
        right.legend(fontsize='small', loc='upper right')
    fig.tight_layout()
    fig.savefig(out / 'fitness.png', dpi=110)
    plt.close(fig)


def plot_successes(audit: ExperienceAudit, out: Path, plt, most: int = 40) -> None:
    """One row per sequence that reached the goal (the first ``most``): each of its episodes over training,
    a dot where it succeeded, coloured by who ran it. A success that carries to new placements is a row of dots."""
    rows = audit.success_rows()[:most]
    fig, ax = plt.subplots(figsize=(8, 1.8 + 0.22 * max(len(rows), 4)))
    colors = dict(zip(SOURCES, ('tab:blue', 'tab:green', 'tab:orange')))
    for y, row in enumerate(rows):
        runs = audit.sequences[row['sequence']].runs
        failed = [r.at for r in runs if not r.success]
        ax.scatter(failed, [y] * len(failed), marker='|', color='0.6', s=30)
        for r in (r for r in runs if r.success):
            ax.scatter([r.at], [y], marker='o', s=18, color=colors.get(r.source, 'black'))
    for source, color in colors.items():
        ax.scatter([], [], marker='o', s=18, color=color, label=f'success ({source})')
    ax.scatter([], [], marker='|', color='0.6', label='failure')
    ax.set_yticks(range(len(rows)), [f"{r['sequence']} ({r['successes']}/{r['episodes']})" for r in rows],
                  fontsize='x-small')
    ax.invert_yaxis()
    ax.set_xlabel('transitions recorded')
    ax.set_title('sequences that reached the goal: every episode they ran', fontsize='medium')
    ax.legend(fontsize='x-small', loc='lower left', ncol=4)
    fig.tight_layout()
    fig.savefig(out / 'successes.png', dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag')
    parser.add_argument('--out')
    parser.add_argument('--every', type=int, default=500, help='transitions between samples')
    parser.add_argument('--no-plots', action='store_true')
    args = parser.parse_args(argv)
    bag = Path(args.bag)
    out = Path(args.out) if args.out else bag / 'audit'
    audit = ExperienceAudit(args.every)
    try:
        read(bag, audit)
    except Exception as err:      # noqa: BLE001 - any unreadable bag: say which and why
        print(f'audit: cannot read {bag}: {err}', file=sys.stderr)
        return 1
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / 'proportion.csv', audit.rows)
    write_csv(out / 'types.csv', audit.type_rows)
    write_csv(out / 'fitness.csv', audit.fitness_rows)
    write_csv(out / 'successes.csv', audit.success_rows())
    if not args.no_plots:
        plots(audit, out)
    s = audit.summary()
    (out / 'summary.json').write_text(json.dumps(s, indent=2) + '\n')
    print(f'{bag}: {audit.transitions} transitions ({", ".join(f"{src} {audit.by_source[src]}" for src in SOURCES)}), '
          f'{s["successful"]} successful; {len(audit.fitness_rows)} RL episodes -> {out}')
    first = audit.first_success
    print('  first success: ' + (f'{first["env_steps"]:,} transitions in, from {first["source"]}' if first else 'none'))
    print('  episodes ended: ' + '; '.join(f'{src} ' + ', '.join(f'{e} {n}' for e, n in ends.items())
                                           for src, ends in s['episodes_ended'].items()))
    print(f'  {s["successful_sequences"]} sequences reached the goal, {s["rl_successes"]} of them first in an RL '
          f'episode; those ran {s["rl_success_reruns"]} times more and succeeded {s["rl_success_rerun_successes"]}; '
          f'{s["rl_successes_never_rerun"]} of them never ran again')
    if audit.operators:
        print('  offspring that reached the goal, per operator: ' + ', '.join(
            f'{o} {c["reached_goal"]}/{c["offspring"]}' for o, c in sorted(audit.operators.items())))
    return 0


if __name__ == '__main__':
    sys.exit(main())
