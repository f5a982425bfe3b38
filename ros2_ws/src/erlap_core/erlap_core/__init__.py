"""The contract every ERLAP node shares, and nothing heavy (no PyTorch, no MuJoCo).

  experience   what an executed primitive is (Experience, EpisodeRecord), the action space, the
               PrimitiveEnvironment protocol and ``roll_out``, the one loop that runs an episode
  geometry     the yaw of a quaternion and the kinds of scene element, for tasks and gene frames
  topics       topic and service names, QoS profiles
  messages     conversions between those and erlap_msgs
  calls        waiting on rclpy futures, service calls, ``run_node``
  sim_client   a sim session (or a real-robot driver's) as a PrimitiveEnvironment
  files        the small JSON files a run leaves, written atomically
"""
