# Parameters of erlap_sim/sim_node (`--ros-args --params-file <this file>`). `/**` matches any namespace.
/**:
  ros__parameters:
    task: lift                  # default task of sessions whose ResetEpisode names none
    reward_mode: dense          # dense | sparse
    library: primitives         # primitives (reach, grasp, release, open, micro_move) | atomic (flat SAC)
    max_execution_length: 0     # cap L on the sum of execution lengths per episode; 0 = the task's own
    seed: 0                     # first placement seed of each session (sessions are offset from it)
    max_sessions: 16
    workspace_low: [0.0]        # [x, y, z] in m to override the task's workspace; [0.0] keeps it
    workspace_high: [0.0]
    feedback_every: 1           # control steps between ExecutePrimitive feedback messages
    realtime_factor: 0.0        # pace control steps at this many times real time (1.0 = real time); 0 = unpaced
    action_result_timeout: 1.0  # s a finished goal's result stays available to a client that asks late
