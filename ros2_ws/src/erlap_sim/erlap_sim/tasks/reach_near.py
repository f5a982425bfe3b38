"""reach_near: reach, with the target 5-15 cm from where the grip starts (the flat learners' learning test)."""

from __future__ import annotations

import mujoco
import numpy as np

from ..primitives import Workspace
from .reach import Reach


class ReachNear(Reach):
    """Bring the grip point within 3 cm of a target 5-15 cm from its home pose, in any direction.

    reach's targets lie 37-56 cm from the home grip pose, where 1 - tanh(10 d) pays next to nothing for
    most of the way: an atomic policy (3-4 cm per control step) must find a first success by chance, and
    flat SAC and TD3 did not in 20,000 steps. Here the shaped reward guides from the first step, so the
    flat learners' learning test can see them learn through the real sim node in a few CPU minutes.
    """
    name = 'reach_near'
    workspace = Workspace(low=(-0.45, -0.2, 1.1), high=(-0.05, 0.2, 1.45))    # home grip (-0.25, 0, 1.29) ± 20 cm
    near = (0.05, 0.15)

    def reset(self, model, data, rng):
        mujoco.mj_kinematics(model, data)          # the grip site at the home pose the env just set
        direction = rng.normal(size=3)
        offset = rng.uniform(*self.near) * direction / np.linalg.norm(direction)
        model.site_pos[self.target_site] = self.grip(data) + offset
