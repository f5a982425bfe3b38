# Parameters of erlap_learner/learner_node (`--ros-args --params-file <this file>`).
/**:
  ros__parameters:
    task: lift                 # task the learner's sessions reset to
    reward_mode: dense         # dense | sparse
    library: primitives        # primitives (hierarchical SAC) | atomic (the flat-SAC baseline)
    sim_namespace: ""          # namespace of the sim node, e.g. /sim1
    session: learner           # the sim session of the RL episodes
    run_dir: runs/learner      # checkpoints/learner.pt and episodes.csv go here
    resume: false              # continue from run_dir/checkpoints/learner.pt
    checkpoint_every: 100      # episodes between checkpoints (one more is written on stop) ...
    checkpoint_period: 60.0    # ... or seconds, whichever comes first: what a crash can cost at most
    checkpoint_buffer: true    # include replay buffer D in checkpoints (exact resume)
    progress_period: 5.0       # s between progress lines and /erlap/learner_stats
    torch_threads: 1           # leave the other core to the sim
    sim_timeout: 10.0          # s without an answer before the sim counts as gone
    reset_retry: 0.5          # s before an unanswered reset is sent again (doubling; a slow driver sets more)
    sim_interface: service     # service (step_primitive, the fast path) | action (execute_primitive)
    seed: 0
    algorithm: sac             # sac (hierarchical; flat SAC on library atomic) | td3 (flat: library atomic only)
    total_rl_steps: 0          # RL primitives to run; 0 = until stopped
    warmup_steps: 500          # uniformly random primitives first
    learning_starts: 500       # transitions in D before the first update
    updates_per_step: 1.0      # gradient updates per RL primitive
    updates_per_evolver_step: 1.0  # ... per transition the evolver adds to D (1: one per env step; 0: Algorithm 1's)
    buffer_size: 300000
    replay_mode: uniform       # uniform | per (MAPLE+PER: half successful, half failed)
    recent_window: 50          # episodes in the progress line's success rate and return
    hold_temperatures_until_success: false  # SAC's temperatures stay at sac.initial_alpha until D has a success
    warmup_until_success: false  # uniformly random primitives, as in the warm-up, until D has a success
    evolver_steps_per_rl_step: 1.0  # wait before an RL episode while the evolver's transitions trail this share
                                    # (0: never); the evolver's steps_per_rl_step
    sac:
      hidden: [256, 256]
      batch_size: 256
      gamma: 0.9               # per primitive; episodes are 2-20 primitives
      tau: 0.005
      actor_lr: 0.0003
      critic_lr: 0.0003
      alpha_lr: 0.0003
      initial_alpha: 0.2
      type_entropy_scale: 0.5  # target entropy of pi_a = 0.5 log(n_types)
      param_entropy_per_dim: -1.0   # target entropy of pi_p^a = -d_a
      reward_scale: 10.0       # rewards enter the critic times this (dense returns are in [0, 1])
      success_reward: -1.0     # per-step value of an absorbing success state (0 = plain terminal; -1 = the task's)
      # success_lower_bound:   targets of a successful episode's transitions >= the return it got (MCAC);
      #                        by task: on for dense cleanup, off elsewhere (sac.DENSE_TASK_DEFAULTS)
      self_imitation: 0.0      # weight of imitating successful episodes' primitives the critic rates above
                               # the policy's (Q filter); 0 = off (scripts/compare's ERLAP-imitate: 1.0)
      update_precision: auto   # auto (bfloat16 where the CPU has AMX/AVX512-BF16, else float32) | float32 | bfloat16
      normalize_observations: true  # standardize inputs by running statistics of D's states
      obs_min_std: 0.01        # floor of those standard deviations (1 unit per cm at most)
      obs_clip: 10.0           # standardized inputs are clipped to +-this
    td3:                       # TD3's own settings (algorithm td3); it shares the sac section's networks,
                               # batch, discount, learning rates, reward scale, precision and normalization
      exploration_noise: 0.1   # std of the Gaussian added to the actor's action when acting
      policy_noise: 0.2        # std of the target policy smoothing noise ...
      noise_clip: 0.5          # ... clipped to +-this
      policy_delay: 2          # critic updates per actor and target update
