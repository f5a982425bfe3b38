# State of the evolver's two populations, published after every change.

std_msgs/Header header
uint32 success_size          # |P_s|
uint32 development_size      # |P_d|
float64 success_best         # best fitness in P_s (NaN when empty)
float64 success_mean         # mean fitness in P_s (NaN when empty)
float64 development_best     # best fitness in P_d (NaN when empty)
float64 development_mean     # mean fitness in P_d (NaN when empty)
uint64 development_samples   # N: total executions of P_d individuals
uint64 rl_sequences_seen     # RL sequences received
uint64 executions            # individuals executed so far (both populations)
uint64 instantiations        # primitives whose parameters the learner's parameter networks supplied
uint32 success_lineages      # distinct RL sequences that P_s's individuals descend from
uint32 development_lineages  # the same for P_d
string[] success_origins     # origin of each P_s individual
string[] development_origins # origin of each P_d individual
string[] operators           # the operators that made offspring so far (crossover, mutation_<kind>)
uint32[] offspring           # per operator: offspring that entered P_d
uint32[] successful_offspring  # per operator: those of them whose executions reached the goal at least once
