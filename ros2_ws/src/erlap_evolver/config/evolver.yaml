# Parameters of erlap_evolver/evolver_node (`--ros-args --params-file <this file>`).
/**:
  ros__parameters:
    task: lift
    reward_mode: dense
    library: primitives
    sim_namespace: ""
    session: evolver                  # the evolver's own sim session
    state_path: runs/evolver/populations.json   # saved atomically, reloaded on start
    success_share: 0.5                # share of executions drawn from P_s; the rest from P_d by UCB
    steps_per_rl_step: 1.0            # EA primitives per RL primitive at most (paper: equal halves); 0 = no limit
                                      # (the learner's evolver_steps_per_rl_step waits for this share: set both)
    save_every: 10                    # executions between saves
    summary_period: 5.0               # s between /erlap/population summaries
    deterministic_instantiation: false
    sim_timeout: 10.0
    reset_retry: 0.5          # s before an unanswered reset is sent again (doubling; a slow driver sets more)
    sim_interface: service     # service (step_primitive, the fast path) | action (execute_primitive)
    placement: fresh           # fresh: every execution on a new placement (the fitness EMA then averages
                               # over scenes); own: always the placement the individual came from
    seed: 0
    gene_frame: object                # object: pose parameters stored relative to the TaskSpec's scene elements,
                                      # decoded against the observation before each primitive; world: the paper's
    anchor_rule: nearest_xy           # an object-frame gene's anchor: the element nearest its target in x/y
                                      # when it started (nearest_xyz, grip_when_holding measured equal)
    # rank and keep_instantiated_successes default by reward_mode, so they are not stated here (a value
    # here would win over both modes' defaults); set them here, or with -p, to choose:
    #   rank: fitness (dense default; the paper's) | success_first (success rate, then fitness: for dense
    #     rewards where holding pays more on average than a risky finish) | novelty (fitness, then novelty)
    #     | progress (sparse default: fitness, then the share of the task's LTL formula met; every fitness
    #     is 0 before a first success)
    #   keep_instantiated_successes: false (dense default) | true (sparse default): an execution whose
    #     re-instantiated primitives reached the goal joins P_s as the sequence it ran (otherwise the
    #     learner instantiates the primitives again at every execution, and the success may not recur)
    novelty_k: 10                     # novelty: mean distance of an outcome to its k nearest earlier ones
    novelty_archive: 2000             # ... among the last this many
    success_size: 10                  # |P_s|
    development_size: 40              # |P_d|
    evolve_every: 10                  # T: RL episodes between generations
    offspring: 8                      # offspring per generation
    ucb_c: 4.0                        # C of the UCB score (paper: 4), on the summed reward L f (f: the episode
                                      # return, a time average over the horizon L; L f: robosuite's per-step sum)
    ema_old: 0.9                      # P_s fitness EMA: f_i <- 0.9 f_i + 0.1 f (paper)
    ema_new: 0.1
    crossover_prob: 0.3               # share of offspring from crossover of the top two of P_s
    replace_prob: 0.25                # mutation kinds, relative weights
    delete_prob: 0.25
    add_prob: 0.25
    gauss_prob: 0.25
    gauss_sigma: 0.1                  # std of the Gaussian disturbance of world-frame genes (normalized units)
    gauss_sigma_cm: 1.0               # ... of object-frame genes: their anchor-relative position (cm)
    gauss_sigma_deg: 5.0              # ... and their relative yaw (degrees)
    segment_min: 0.25                 # segment lengths: 1/4 to 1/2 of the parent's max length (paper)
    segment_max: 0.5
