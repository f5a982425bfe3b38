# A whole primitive sequence: an RL episode's S_RL or an individual of the populations.

string id                       # unique id, e.g. "rl-42" or "pd-17"
erlap_msgs/Primitive[] primitives  # the primitives in execution order
float32[] start_states          # the observation before each primitive, concatenated (len(primitives) x
                                # observation_dim values; empty if unknown): object-frame genes are encoded from it
float64 fitness                 # accumulated reward f (for individuals: the population's estimate)
string origin                   # rl | crossover | mutation_replace | mutation_delete | mutation_add | mutation_gauss
string task                     # task the sequence was produced on
uint32 seed                     # episode seed the sequence was executed with (0 if unknown)
bool success                    # whether the execution that produced `fitness` reached the task goal
uint32 execution_length         # sum of the primitives' execution lengths l
bool lost                       # whether that execution ended with an object off the table
float32 progress                # share of the task's LTL formula that execution met (PrimitiveResult.progress)
