# One executed primitive as experience (s, xi, r, s'), published on /erlap/experience.

std_msgs/Header header       # stamp = when the primitive finished
string episode_id            # its episode: an RL episode id, or <individual id>#<n> for an evolver execution
uint32 step                  # index of the primitive within its episode
string task                  # task name
float32[] state              # s
erlap_msgs/Primitive primitive  # xi = (a, x) as executed (normalized params)
float32 reward               # r
float32[] next_state         # s'
bool terminal                # s' is terminal (success, or an object lost): no bootstrap
bool truncated               # the episode ended at the cap (or the sequence ended) after this step: bootstrap
bool success                 # the task goal holds in s'
uint32 execution_length      # l of the primitive
string source                # one of the sources below

string SOURCE_RL="rl"        # the learner's own RL episodes
string SOURCE_SUCCESS="p_s"  # executions of success-population (P_s) individuals
string SOURCE_DEVELOPMENT="p_d"  # executions of development-population (P_d) individuals
string SOURCE_EVAL="eval"    # evaluation episodes (never added to D)
