"""The built workspace: four packages, every declared executable installed where `ros2 run` looks."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

EXECUTABLES = {'erlap_sim': ['sim_node'], 'erlap_learner': ['learner_node', 'recorder'],
               'erlap_evolver': ['evolver_node']}


def test_colcon_built_all_four_packages():
    install = ROOT / 'ros2_ws' / 'install'
    for package in ['erlap_msgs', *EXECUTABLES]:
        assert (install / package / 'share' / package / 'package.xml').is_file(), package
    for package, executables in EXECUTABLES.items():
        for exe in executables:
            assert (install / package / 'lib' / package / exe).is_file(), f'{package}/{exe}'


def test_interfaces_import_in_a_fresh_interpreter():
    code = ('from erlap_msgs.action import ExecutePrimitive; from erlap_msgs.srv import ResetEpisode, '
            'StepPrimitive, InstantiatePrimitive; from erlap_msgs.msg import Transition, PrimitiveSequence; '
            'print(ExecutePrimitive.Goal().primitive.MICRO_MOVE)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '4'
