"""Dual populations of ERLAP (paper: "Dual-population Evolutionary Mechanism"), without ROS.

P_s (success population) keeps the best primitive sequences seen; P_d (development population) holds
offspring of P_s and is explored by UCB. Every rule is a method named after what the paper says:
  offer_rl          S_RL replaces the weakest of P_s when it is better
  evolve            every T RL episodes, operators turn P_s individuals into offspring for P_d
  sample_success    P_s individuals are picked at random; update_success: f_i <- 0.9 f_i + 0.1 f (Eq. 5)
  sample_development  UCB: U_i = inf if n_i = 0 else L f_i + C sqrt(log N / n_i) (Eq. 6);
                    update_development: f_i <- ((n_i - 1) f_i + f) / n_i (Eq. 7)
  promote           the best of P_d replaces the weakest of P_s when it is better
  offer_instantiated  (this project's option ``keep_instantiated_successes``) the sequence that an execution of
                    re-instantiated genes ran, where it reached the goal, enters P_s as S_RL would
"Better" is the fitness, as in the paper, or with this project's ``rank`` option (``merit``; the table of
ranks is in docs/evolver.md) the success rate first, or the fitness with novelty or with progress along the
task's LTL formula breaking its ties, which are all 0 under a sparse reward before a first success.
``record`` applies an execution's outcome to the individual's population; it never changes the genes, and
primitives flagged for re-instantiation are drawn afresh at every execution. So an individual whose draw once
reached the goal may seldom reach it again; with ``keep_instantiated_successes`` the sequence it ran joins
P_s as a new individual (origin ``instantiated``).
"""

from __future__ import annotations

import json
import math
import os
from collections import Counter, deque
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
from erlap_core.experience import SOURCE_DEVELOPMENT, SOURCE_SUCCESS

from .config import EvolverConfig
from .frames import WORLD_FRAME
from .operators import Gene, Library, crossover, mutate

SUCCESS, DEVELOPMENT = SOURCE_SUCCESS, SOURCE_DEVELOPMENT
FILE_VERSION = 2           # 2: the gene frame is saved; version-1 files hold world-frame genes
INSTANTIATED = 'instantiated'   # origin of a sequence kept as an execution of re-instantiated genes ran it
EXECUTED = ('rl', INSTANTIATED)  # origins of sequences that entered as they ran, not as an operator's offspring


class PopulationsMismatch(ValueError):
    """A populations file that holds genes of another frame than the evolver is configured for."""


@dataclass
class Individual:
    id: str
    genes: list[Gene]
    fitness: float
    origin: str                 # rl | instantiated | crossover | mutation_replace | mutation_delete | mutation_add |
    #                             mutation_gauss
    seed: int                   # placement it came from (and runs on with placement "own")
    samples: int = 0            # n_i: executions since it entered its population
    success_rate: float = 0.0   # share of executions that reached the goal (Eq. 5 / Eq. 7 applied to 0 / 1)
    goal_runs: int = 0          # its executions that reached the goal (an offspring inherits a rate, not these)
    novelty: float = 0.0        # how far its executions' outcomes lay from earlier ones (Eq. 5 / Eq. 7 applied)
    progress: float = 0.0       # share of the task's formula its executions met (Eq. 5 / Eq. 7 applied)
    lineage: str = ''           # id of the RL sequence (S_RL) it descends from; its own id if ''

    def __post_init__(self):
        self.lineage = self.lineage or self.id

    def key(self) -> tuple:
        """Identity of what gets executed: the placement seed and every primitive."""
        return self.seed, tuple(g.key() for g in self.genes)

    @property
    def needs_instantiation(self) -> bool:
        return any(g.reinstantiate for g in self.genes)

    def to_json(self) -> dict:
        d = asdict(self)
        d['genes'] = [g.to_json() for g in self.genes]
        return d

    @classmethod
    def from_json(cls, d: dict) -> 'Individual':
        known = {f.name for f in fields(cls)}          # older files also hold a 'success' flag, never read
        return cls(**{k: v for k, v in d.items() if k in known and k != 'genes'},
                   genes=[Gene.from_json(g) for g in d['genes']])


class Populations:
    def __init__(self, library: Library, config: EvolverConfig | None = None):
        self.library = library
        self.config = config or EvolverConfig()
        self.rng = np.random.default_rng(self.config.seed)
        self.success: list[Individual] = []
        self.development: list[Individual] = []
        self.development_samples = 0    # N of Eq. 6: executions of current P_d members
        self.rl_seen = 0
        self.executions = 0
        self.instantiations = 0         # re-instantiated primitives executed (counted by the node)
        self.instantiated_kept = 0      # executions of them that reached the goal, offered to P_s as they ran
        self.generations = 0
        self.next_id = 0
        # per operator: offspring that entered P_d, and those of them that reached the goal at least once
        self.offspring: Counter[str] = Counter()
        self.successful_offspring: Counter[str] = Counter()
        self.outcomes: deque[np.ndarray] = deque(maxlen=self.config.novelty_archive)   # for novelty

    def new_id(self, prefix: str) -> str:
        self.next_id += 1
        return f'{prefix}-{self.next_id}'

    def merit(self, individual: Individual) -> tuple[float, ...]:
        """What P_s compares: the fitness, (success rate, fitness) with rank success_first, or (fitness,
        novelty) and (fitness, progress) with those ranks."""
        if self.config.rank == 'success_first':
            return individual.success_rate, individual.fitness
        if self.config.rank == 'novelty':
            return individual.fitness, individual.novelty
        if self.config.rank == 'progress':
            return individual.fitness, individual.progress
        return (individual.fitness,)

    # -- P_s ----------------------------------------------------------------------------------------
    def weakest_success(self) -> int:
        return min(range(len(self.success)), key=lambda k: self.merit(self.success[k]))

    def offer_rl(self, individual: Individual) -> bool:
        """S_RL enters P_s if there is room or it beats the weakest member. Returns whether it entered.
        Also counts RL episodes; ``generation_due`` says when T of them have passed."""
        self.rl_seen += 1
        return self._enter_success(individual)

    def offer_instantiated(self, individual: Individual) -> bool:
        """The sequence an execution of re-instantiated genes ran, where it reached the goal: it enters P_s
        as S_RL does (room, or better than the weakest), without counting as an RL episode."""
        self.instantiated_kept += 1
        return self._enter_success(individual)

    def _enter_success(self, individual: Individual) -> bool:
        individual.samples = 0
        if len(self.success) < self.config.success_size:
            self.success.append(individual)
            return True
        weakest = self.weakest_success()
        if self.merit(individual) > self.merit(self.success[weakest]):
            self.success[weakest] = individual
            return True
        return False

    def sample_success(self) -> Individual | None:
        if not self.success:
            return None
        return self.success[int(self.rng.integers(len(self.success)))]

    def update_success(self, individual: Individual, f: float, success: bool = False) -> None:
        """Eq. 5: f_i <- alpha f_i + beta f (alpha = 0.9, beta = 0.1); the success rate alike."""
        old, new = self.config.ema_old, self.config.ema_new
        individual.fitness = old * individual.fitness + new * f
        individual.success_rate = old * individual.success_rate + new * float(success)
        individual.samples += 1
        self.executions += 1
        self._count_goal(individual, success)

    # -- P_d ----------------------------------------------------------------------------------------
    def generation_due(self) -> bool:
        return self.rl_seen > 0 and self.rl_seen % self.config.evolve_every == 0

    def evolve(self) -> list[Individual]:
        """One generation: crossover of the top two of P_s and mutations of P_s members, into P_d."""
        if not self.success:
            return []
        ops, children = self.config.operators, []
        ranked = sorted(self.success, key=self.merit, reverse=True)
        known = {i.key() for i in self.success + self.development}
        attempts = 0
        while len(children) < self.config.offspring and attempts < 4 * self.config.offspring:
            attempts += 1
            if len(ranked) >= 2 and self.rng.random() < ops.crossover_prob:
                a, b = ranked[0], ranked[1]
                # each child keeps the placement of the parent it takes its frame of genes from
                for genes, parent in zip(crossover(a.genes, b.genes, self.library, ops, self.rng), (a, b)):
                    children.append(Individual(self.new_id('pd'), genes, max(a.fitness, b.fitness), 'crossover',
                                               parent.seed, success_rate=max(a.success_rate, b.success_rate),
                                               progress=max(a.progress, b.progress), lineage=parent.lineage))
            else:
                parent = self.success[int(self.rng.integers(len(self.success)))]
                genes, kind = mutate(parent.genes, self.library, ops, self.rng)
                children.append(Individual(self.new_id('pd'), genes, parent.fitness, f'mutation_{kind}',
                                           parent.seed, success_rate=parent.success_rate, progress=parent.progress,
                                           lineage=parent.lineage))
        # copies of existing members are dropped: crossover of two equal parents (P_s converging on one
        # sequence) would otherwise fill P_d with clones that teach nothing new
        unique = []
        for child in children:
            if child.key() not in known:
                known.add(child.key())
                unique.append(child)
        children = unique[:self.config.offspring]
        for child in children:
            self._enter_development(child)
            self.offspring[child.origin] += 1
        self.generations += 1
        return children

    def _enter_development(self, individual: Individual) -> None:
        """Offspring enter unsampled (U = inf). A full P_d first drops its worst sampled member, so no
        offspring is discarded before its first evaluation; if none is sampled yet, the oldest."""
        individual.samples = 0
        if len(self.development) >= self.config.development_size:
            sampled = [k for k, i in enumerate(self.development) if i.samples > 0]
            drop = min(sampled, key=lambda k: self.development[k].fitness) if sampled else 0
            self.development_samples -= self.development[drop].samples
            del self.development[drop]
        self.development.append(individual)

    def ucb(self) -> np.ndarray:
        """Eq. 6 for every P_d member: U_i = inf if n_i = 0, else L f_i + C sqrt(log N / n_i) (L f: the
        summed per-step reward, see EvolverConfig.ucb_c)."""
        n_total, horizon = max(self.development_samples, 1), self.library.max_execution_length
        return np.array([math.inf if i.samples == 0 else
                         horizon * i.fitness + self.config.ucb_c * math.sqrt(math.log(n_total) / i.samples)
                         for i in self.development])

    def sample_development(self) -> Individual | None:
        """The P_d member with the highest U (the first of equals: unsampled ones in arrival order)."""
        if not self.development:
            return None
        return self.development[int(np.argmax(self.ucb()))]

    def update_development(self, individual: Individual, f: float, success: bool = False) -> None:
        """Eq. 7: f_i <- ((n_i - 1) f_i + f) / n_i, after counting this execution in n_i and N; the
        success rate alike."""
        individual.samples += 1
        self.development_samples += 1
        n = individual.samples
        individual.fitness = ((n - 1) * individual.fitness + f) / n
        individual.success_rate = ((n - 1) * individual.success_rate + float(success)) / n
        self.executions += 1
        self._count_goal(individual, success)

    def _count_goal(self, individual: Individual, success: bool) -> None:
        """An execution that reached the goal; an offspring's first one counts for its operator."""
        if not success:
            return
        if individual.goal_runs == 0 and individual.origin not in EXECUTED:
            self.successful_offspring[individual.origin] += 1
        individual.goal_runs += 1

    def record(self, individual: Individual, source: str, f: float, success: bool,
               outcome: np.ndarray | None = None, lost: bool = False, progress: float = 0.0) -> None:
        """An execution's result: Eq. 5 in P_s, Eq. 7 and a promotion check in P_d. ``outcome`` (the objects'
        final positions) updates the individual's novelty the same way, where the rank reads it (else the archive
        of outcomes would grow the populations file for nothing), and ``progress`` (along the task's formula, as
        ``EpisodeRecord.progress_earned`` credits it) its progress. An execution that ``lost`` an object (it left
        the table, which ends the episode) earns no novelty, and its outcome stays out of the archive: the
        farthest outcome is off the table, and ranked by it P_s kept sequences that knock the object away. The
        genes stay as they are."""
        if outcome is not None and self.config.rank == 'novelty':
            self._blend(individual, 'novelty', 0.0 if lost else self.novelty(outcome), source)
        if self.config.rank == 'progress':
            self._blend(individual, 'progress', progress, source)
        if source == SUCCESS:
            self.update_success(individual, f, success)
        else:
            self.update_development(individual, f, success)
            self.promote()

    def _blend(self, individual: Individual, name: str, value: float, source: str) -> None:
        """Apply an execution's ``value`` to the individual's estimate ``name`` as its fitness is: Eq. 5 in P_s,
        Eq. 7 in P_d (before this execution counts in n_i)."""
        old = getattr(individual, name)
        if source == SUCCESS:
            blended = self.config.ema_old * old + self.config.ema_new * value
        else:
            blended = (individual.samples * old + value) / (individual.samples + 1)
        setattr(individual, name, blended)

    def novelty(self, outcome: np.ndarray) -> float:
        """Mean distance of ``outcome`` to its novelty_k nearest earlier outcomes (0 for the first); then
        it joins them."""
        outcome = np.asarray(outcome, float)
        known = [o for o in self.outcomes if o.shape == outcome.shape]
        self.outcomes.append(outcome)
        if not known:
            return 0.0
        distances = np.sort(np.linalg.norm(np.asarray(known) - outcome, axis=1))
        return float(distances[:self.config.novelty_k].mean())

    def promote(self) -> Individual | None:
        """The best evaluated P_d member moves to P_s when it beats P_s's weakest (or P_s has room)."""
        sampled = [i for i in self.development if i.samples > 0]
        if not sampled:
            return None
        best = max(sampled, key=self.merit)
        if len(self.success) < self.config.success_size or \
                self.merit(best) > self.merit(self.success[self.weakest_success()]):
            self.development.remove(best)
            self.development_samples -= best.samples
            self._enter_success(best)
            return best
        return None

    # -- summary and persistence --------------------------------------------------------------------
    def summary(self) -> dict:
        def stats(pop):
            f = [i.fitness for i in pop]
            return (float(max(f)), float(np.mean(f))) if f else (math.nan, math.nan)   # the message takes floats
        (sb, sm), (db, dm) = stats(self.success), stats(self.development)
        return {'success_size': len(self.success), 'development_size': len(self.development),
                'success_best': sb, 'success_mean': sm, 'development_best': db, 'development_mean': dm,
                'development_samples': self.development_samples, 'rl_sequences_seen': self.rl_seen,
                'executions': self.executions, 'instantiations': self.instantiations,
                # a P_s of one lineage has stopped exploring: all its offspring vary one RL sequence
                'success_lineages': len({i.lineage for i in self.success}),
                'development_lineages': len({i.lineage for i in self.development}),
                'success_origins': [i.origin for i in self.success],
                'development_origins': [i.origin for i in self.development],
                'operators': sorted(self.offspring), 'offspring': [self.offspring[o] for o in sorted(self.offspring)],
                'successful_offspring': [self.successful_offspring[o] for o in sorted(self.offspring)]}

    def to_json(self) -> dict:
        return {'version': FILE_VERSION, 'gene_frame': self.config.gene_frame, 'anchor_rule': self.config.anchor_rule,
                'success': [i.to_json() for i in self.success],
                'development': [i.to_json() for i in self.development],
                'development_samples': self.development_samples, 'rl_seen': self.rl_seen,
                'executions': self.executions, 'instantiations': self.instantiations,
                'instantiated_kept': self.instantiated_kept, 'generations': self.generations, 'next_id': self.next_id,
                'offspring': dict(self.offspring), 'successful_offspring': dict(self.successful_offspring),
                'outcomes': [o.tolist() for o in self.outcomes],
                'rng': self.rng.bit_generator.state}

    def load_json(self, d: dict) -> None:
        """PopulationsMismatch if the file's genes are of another frame (version 1: world-frame genes)."""
        frame = d.get('gene_frame', WORLD_FRAME)
        if frame != self.config.gene_frame:
            old = ' (written before gene frames existed)' if 'gene_frame' not in d else ''
            raise PopulationsMismatch(
                f'it holds {frame}-frame genes{old}'
                f' and this evolver runs gene_frame {self.config.gene_frame}: continue it with '
                f'gene_frame:={frame}, or move the file away to start new populations')
        self.success = [Individual.from_json(i) for i in d['success']]
        self.development = [Individual.from_json(i) for i in d['development']]
        self.development_samples, self.rl_seen = d['development_samples'], d['rl_seen']
        self.executions, self.generations, self.next_id = d['executions'], d['generations'], d['next_id']
        self.instantiations = d['instantiations']
        self.instantiated_kept = d.get('instantiated_kept', 0)      # older files: not counted
        self.offspring = Counter(d.get('offspring', {}))          # older files: not counted
        self.successful_offspring = Counter(d.get('successful_offspring', {}))
        self.outcomes = deque((np.asarray(o, float) for o in d.get('outcomes', [])), maxlen=self.config.novelty_archive)
        self.rng.bit_generator.state = d['rng']

    def save(self, path: str | os.PathLike) -> None:
        """Atomically: a reader (or a restart after kill -9) sees the old file or the new one."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f'.{path.name}.tmp-{os.getpid()}')
        with open(tmp, 'w') as f:
            json.dump(self.to_json(), f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)

    def load(self, path: str | os.PathLike) -> None:
        with open(path) as f:
            self.load_json(json.load(f))
