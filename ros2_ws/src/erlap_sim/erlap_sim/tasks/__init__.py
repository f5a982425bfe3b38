"""The manipulation suite: one module per task (scene class and scripted oracle side by side), and the registry.

Each task's MJCF scene is ``erlap_sim/assets/<scene>``; ``base`` holds the table, the Task base class, the
scene elements the TaskSpec lists and the oracles' helpers.
"""

from .base import GOAL, OBJECT, SceneElement, Task
from .cleanup import Cleanup
from .lift import Lift
from .lift_can import LiftCan
from .nut_assembly import NutAssembly
from .peg_insert import PegInsert
from .pick_place import PickPlace
from .put_into_drawer import PutIntoDrawer
from .reach import Reach
from .reach_near import ReachNear
from .stack import Stack

TASKS: dict[str, type[Task]] = {t.name: t for t in (Reach, Lift, Stack, PickPlace, NutAssembly, PegInsert,
                                                    Cleanup, PutIntoDrawer, LiftCan, ReachNear)}

__all__ = ['GOAL', 'OBJECT', 'SceneElement', 'TASKS', 'Task']
