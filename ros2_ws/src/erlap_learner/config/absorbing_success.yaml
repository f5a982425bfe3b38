# Laid over learner.yaml (scripts/train --learner-params <this file>): a success is worth staying at the
# goal for the rest of time, as the learner discounts it.
#
# Why: an episode ends on success and is paid the share of the horizon L still left, which makes the
# undiscounted return largest for finishing. The learner discounts by gamma = 0.9 per primitive and
# bootstraps at the cap L, so a state it can hold (stack: cube A lifted, up to 0.75 of the goal's
# reward per control step) is worth up to 0.75 * (20 / 150) / (1 - 0.9) = 1.0 to it, while stacking
# pays the share of L left, 0.7-0.9 in the stack runs. Holding is the better bet. An absorbing success
# state paying the goal's reward per primitive (1 per control step over a mean primitive of 20 control
# steps, as a share of L = 150) adds 0.13 * 0.9 / (1 - 0.9) = 1.2 to every success.
/**:
  ros__parameters:
    sac:
      success_reward: 0.13
