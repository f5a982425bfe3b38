# Everything a learner needs to know about a task: observation layout, primitive library and cap.

string task                                   # task name, e.g. "lift"
string reward_mode                            # dense | sparse
uint32 observation_dim                        # length of every observation vector
erlap_msgs/ObservationField[] observation_layout  # named slices of the observation
erlap_msgs/PrimitiveSpec[] primitives         # the primitive library, one entry per usable type
erlap_msgs/SceneElement[] elements            # objects and goal places, located by observation fields
uint32 max_execution_length                   # cap L: an episode ends before sum(l) would exceed it
float32 control_period                        # seconds of one low-level control step
float32 max_reward                            # largest reward one primitive can return (1.0 for shaped tasks)
float32 success_reward                        # per-primitive value of staying at the goal after a success, for a
                                              # learner that treats success as absorbing; 0: plain terminal
