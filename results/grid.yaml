# The paper's tables as grids of runs: scripts/reproduce [table1] [table2] (scripts/lib/grid.py).
# Budgets are total env steps per run (every source: the learner's primitives and the evolver's); every
# variant of a task gets its task's budget. Finished runs leave records in results/<table>/<task>/.
table1:
  title: "Table 1: dense rewards"
  reward_mode: dense
  tasks:            # task: [column, budget]
    lift: [LIF, 20000]
    pick_place: [PAP, 40000]
    nut_assembly: [NAS, 100000]   # at 60,000 one seed of two was still climbing (64 %): its first successes came late
    peg_insert: [PIN, 60000]
    cleanup: [CUP, 100000]        # at 80,000 both seeds were still climbing (training success 75 and 64 %)
    stack: [STA, 60000]
  # learner_params:  {task: [params files]} laid over the learner's defaults for every variant of a task.
  # None is needed: where the dense reward pays 0.8 or more for holding the object short of the goal (the
  # nut or the peg over its target, cube A lifted, the second cube carried), the task itself makes a
  # success absorbing (Task.success_reward): at plain terminal successes nut_assembly held the nut on 2
  # seeds of 2.
  variants:         # variant of scripts/compare: seeds
    ERLAP: 3
    MAPLE: 3
    SAC: 1
    TD3: 1
    TRAPs: 1          # 3 where its seeds disagree
    ERLAP-success: 0  # a lever, where ERLAP misses: P_s ranked by success rate first (seeds_by_task)
    ERLAP-bound: 0    # a lever, where the learner takes up rare successes late: a successful episode's return
    #                   bounds its critic targets from below (sac.success_lower_bound; seeds_by_task)
    ERLAP-imitate: 0  # a lever, the same: the actors imitate successful episodes' primitives that the critic
    #                   rates above their own choice (sac.self_imitation; seeds_by_task)
  seeds_by_task:    # task: {variant: seeds} where a claim rests on a difference within the spread of 3
    lift: {ERLAP: 5, MAPLE: 5}     # ERLAP's steps to 90 % against evolution off's
    nut_assembly: {ERLAP-success: 3, ERLAP-bound: 1}   # ERLAP-success: the cells that made success_first ERLAP's
    #   rank on the task (by fitness P_s turned away the RL successes that carried). ERLAP-bound on seed 0, whose
    #   learner took up the successes slowly (ERLAP on it: 83 %, training success 62 % at the budget)
    cleanup: {ERLAP-bound: 3, ERLAP-imitate: 3}   # ERLAP-bound: the cells that made the bound cleanup's learner
    #   default (ERLAP without it: 97 / 100 / 67 %; seed 2's P_s had a first success at 14,136 env steps, RL's
    #   success 0 % at 42,310). ERLAP-imitate: ERLAP with it took up P_s's successes ~30,000 env steps late
    # cleanup, ERLAP-success seed 2 (ERLAP's 67 %): 30 %, its first success at 79,040 env steps; run no further
  paper:            # the paper's Table 1, % success, in the order of tasks above
    TD3: [75.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    SAC: [98.0, 0.0, 0.0, 0.0, 0.0, 28.0]
    MAPLE: [100.0, 95.0, 99.0, 100.0, 91.5, 98.0]
    TRAPs: [100.0, 99.3, 100.0, 98.5, 95.0, 98.5]
    ERLAP: [100.0, 98.12, 100.0, 100.0, 97.5, 100.0]
  goal:             # what the table sets out to reach (scripts/lib/goal.py judges each task)
    variants: [ERLAP]
    seeds: 3
    every_seed: 95    # % evaluation success, on each seed
    average: 99.27    # over the tasks' means: the paper's ERLAP
  paper_fewer_steps:   # the paper's "ERLAP uses fewer steps": % reduction over all its tasks
    MAPLE: 30.1
    TRAPs: 18.8         # "more than"
table2:
  title: "Table 2: sparse rewards"
  reward_mode: sparse
  tasks:
    lift: [LIF, 20000]
    pick_place: [PAP, 60000]
    stack: [STA, 100000]
    put_into_drawer: [PID, 100000]
  variants:
    ERLAP: 3          # the evolver's sparse defaults: P_s breaks ties of fitness (all 0 before a first success)
    #                   by progress along the task's LTL formula, and a success of re-instantiated primitives
    #                   joins it as the sequence it ran (erlap_evolver.population.SPARSE_DEFAULTS)
    ERLAP-fitness: 0  # the paper's rule: P_s by fitness, nothing kept; ERLAP's before the sparse defaults, which
    #                   met stack where it had 0 % and lift where one seed of it had 0 %
    ERLAP-novelty: 0  # ties of fitness broken by novelty; records before an execution that lost an object earned
    #                   no novelty are superseded
    ERLAP-progress: 0  # ties broken by progress, nothing kept
    MAPLE: 3
    MAPLE+PER: 3
    TRAPs: 3
  seeds_by_task:     # the levers' cells that were run, kept beside ERLAP's
    lift: {ERLAP-fitness: 3, ERLAP-novelty: 3}
    pick_place: {ERLAP-fitness: 3}            # and ERLAP-novelty seed 1, whose record stays
    stack: {ERLAP-fitness: 1, ERLAP-progress: 1}
    put_into_drawer: {ERLAP-progress: 3}
  paper:
    ERLAP: [100.0, 98.5, 81.8, 77.6]
    MAPLE: [99.1, 78.3, 0.0, 0.0]
    TRAPs: [98.5, 30.5, 0.0, 0.0]
    MAPLE+PER: [99.2, 92.3, 74.6, 0.0]
  goal:
    variants: [ERLAP, ERLAP-fitness, ERLAP-novelty, ERLAP-progress]   # a lever becomes ERLAP's default if it
    #                                                                   meets the goal where ERLAP misses
    seeds: 3
    every_seed: 50
    mean: paper       # each task's mean at or above the paper's ERLAP
  paper_fewer_steps:   # task: % fewer steps than the variant
    MAPLE: {lift: 66.6, stack: 41.7}
    TRAPs: {lift: 40.0}
    MAPLE+PER: {lift: 53.1}
