"""The YAML parameter files state the same defaults as the dataclasses and the sim client they mirror."""

from dataclasses import fields
from pathlib import Path

import pytest
import yaml
from erlap_core.sim_client import SIM_PARAMETERS
from erlap_evolver.config import DENSE_TASK_DEFAULTS, SPARSE_DEFAULTS, EvolverConfig
from erlap_evolver.operators import OperatorConfig
from erlap_learner.learner import LearnerConfig
from erlap_learner.sac import DENSE_TASK_DEFAULTS as SAC_TASK_DEFAULTS
from erlap_learner.sac import SACConfig
from erlap_learner.td3 import TD3Config
from erlap_sim.sim_node import SIM_NODE_PARAMETERS

SRC = Path(__file__).resolve().parents[1] / 'ros2_ws' / 'src'
# the evolver's fields that default by reward mode or by task: evolver.yaml must not state them
BY_MODE_OR_TASK = {*SPARSE_DEFAULTS, *(key for values in DENSE_TASK_DEFAULTS.values() for key in values)}
SAC_BY_TASK = {key for values in SAC_TASK_DEFAULTS.values() for key in values}     # and the learner's


def parameters(package: str, name: str) -> dict:
    return yaml.safe_load((SRC / package / 'config' / name).read_text())['/**']['ros__parameters']


def defaults(cls) -> dict:
    return {f.name: list(f.default) if isinstance(f.default, tuple) else f.default
            for f in fields(cls) if f.name != 'operators'}


@pytest.mark.parametrize('package, name, mirrored', [
    ('erlap_learner', 'learner.yaml', [LearnerConfig]),
    ('erlap_evolver', 'evolver.yaml', [EvolverConfig, OperatorConfig]),
])
def test_yaml_defaults_equal_the_dataclass_defaults(package, name, mirrored):
    values = parameters(package, name)
    for cls in mirrored:
        for key, default in defaults(cls).items():
            if cls is EvolverConfig and key in BY_MODE_OR_TASK:
                # a value in the file would win over the reward mode's or the task's default
                assert key not in values, f'{name} states {key}, which defaults by reward mode and task'
                continue
            assert key in values, f'{name} does not state {cls.__name__}.{key}'
            assert values[key] == pytest.approx(default) if isinstance(default, float) else values[key] == default, \
                f'{name}: {key} is {values[key]!r}, {cls.__name__} says {default!r}'


@pytest.mark.parametrize('section, cls, by_task', [('sac', SACConfig, SAC_BY_TASK), ('td3', TD3Config, set())])
def test_the_agent_sections_equal_their_configs(section, cls, by_task):
    # a value in the file would win over the task's default
    expected = {key: value for key, value in defaults(cls).items() if key not in by_task}
    assert parameters('erlap_learner', 'learner.yaml')[section] == expected


@pytest.mark.parametrize('package, name, session', [('erlap_learner', 'learner.yaml', 'learner'),
                                                     ('erlap_evolver', 'evolver.yaml', 'evolver')])
def test_sim_client_parameters_are_stated_once_with_their_defaults(package, name, session):
    values = parameters(package, name)
    assert {key: values[key] for key in SIM_PARAMETERS} == {**SIM_PARAMETERS, 'session': session}


def test_sim_yaml_states_the_sim_node_s_parameters_and_defaults():
    assert parameters('erlap_sim', 'sim.yaml') == SIM_NODE_PARAMETERS
