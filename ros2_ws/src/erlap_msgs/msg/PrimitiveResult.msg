# Outcome of executing one primitive: shared by the ExecutePrimitive action and the StepPrimitive service.

uint8 OK=0
uint8 UNKNOWN_SESSION=1     # no such session, or it was never reset
uint8 UNKNOWN_TYPE=2        # type is not in the task's primitive library
uint8 WRONG_PARAM_COUNT=3   # params length differs from the type's param_dim
uint8 NON_FINITE_PARAM=4    # a parameter is NaN or infinite
uint8 OUT_OF_RANGE=5        # a parameter is outside [-1, 1]
uint8 EPISODE_OVER=6        # the episode already ended: reset first
uint8 CAP_EXCEEDED=7        # executing it would exceed the cap L; the episode is now over, nothing moved
uint8 CANCELED=8            # the goal was canceled mid-execution; the episode is over
uint8 INTERNAL_ERROR=9      # the simulator or driver failed; see error_message
uint8 UNKNOWN_TASK=10       # ResetEpisode named a task this node does not serve
uint8 BAD_REQUEST=11        # any other malformed request (e.g. unknown reward mode)
uint8 ARM_BUSY=12           # a driver with one arm: another session's episode holds it; reset again soon

uint8 error_code            # OK or one of the codes above
string error_message        # human-readable reason when error_code != OK
float32[] observation       # observation after the primitive (the unchanged one on error)
float32 reward              # reward of this execution (0 on error)
bool success                # the task goal holds after this primitive
bool terminal               # the episode ended in a terminal state (success, or an object lost): do not bootstrap
bool truncated              # the episode ended because the cap L is reached: bootstrap
uint32 execution_length     # l of this primitive (0 on error)
uint32 episode_length       # cumulative sum of l in this episode so far
uint32 physics_steps        # physics substeps simulated for this primitive (0 for a real robot)
float32 progress            # share of the task's LTL formula met so far this episode, in [0, 1]; 0 where the
                            # executor does not track it (the evolver's rank progress reads it, nothing else)
