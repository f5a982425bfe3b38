"""Unit tests of the audit's tallies (no ROS, no bag): messages are fed to ExperienceAudit directly."""

from types import SimpleNamespace

from erlap_msgs.msg import Primitive
from erlap_recorder.audit import ExperienceAudit


def episode(audit: ExperienceAudit, episode_id: str, source: str, success: bool, length: int = 2,
            reward: float = 0.25, lost: bool = False) -> None:
    for step in range(length):
        last = step == length - 1
        audit.transition(SimpleNamespace(episode_id=episode_id, source=source, primitive=Primitive(type=0),
                                         reward=reward, terminal=last and (success or lost),
                                         truncated=last and not (success or lost), success=last and success))


def test_a_sequence_is_followed_from_the_rl_episode_through_its_executions():
    audit = ExperienceAudit(every=1000)
    episode(audit, 'rl-0-7', 'rl', True)          # found by the learner ...
    episode(audit, 'rl-0-8', 'rl', False)
    episode(audit, 'rl-0-7#1', 'p_s', True)       # ... and run again from P_s: once it carries, once not
    episode(audit, 'pd-3#2', 'p_d', True, length=3)
    episode(audit, 'rl-0-7#3', 'p_s', False)
    rows = {r['sequence']: r for r in audit.success_rows()}
    assert set(rows) == {'rl-0-7', 'pd-3'}                   # the failed RL episode reached no goal
    assert [r['sequence'] for r in audit.success_rows()] == ['rl-0-7', 'pd-3']    # in the order first run
    assert rows['rl-0-7'] == {'sequence': 'rl-0-7', 'found_by': 'rl', 'first_at': 2, 'episodes': 3, 'successes': 2,
                              'runs_after_first': 2, 'successes_after_first': 1,
                              'first_success_return': 0.5, 'first_success_primitives': 2}
    assert rows['pd-3']['found_by'] == 'p_d' and rows['pd-3']['first_at'] == 9
    assert rows['pd-3']['first_success_return'] == 0.75 and rows['pd-3']['first_success_primitives'] == 3
    assert audit.success_summary() == {'successful_sequences': 2, 'rl_successes': 1, 'rl_success_reruns': 2,
                                       'rl_success_rerun_successes': 1, 'rl_successes_never_rerun': 0}
    assert audit.successful == {'rl': 2, 'p_s': 2, 'p_d': 3}
    assert audit.first_success == {'env_steps': 2, 'source': 'rl'}     # the transitions recorded when it ended


def test_an_rl_success_the_populations_never_ran_again_is_counted_with_its_return():
    audit = ExperienceAudit(every=1000)
    episode(audit, 'rl-0-1', 'rl', True, length=7, reward=0.06)     # a success late in L: a low return
    episode(audit, 'rl-0-2', 'rl', True, length=3, reward=0.29)
    episode(audit, 'rl-0-2#1', 'p_s', True, length=3, reward=0.29)
    assert audit.success_summary()['rl_successes_never_rerun'] == 1
    rows = {r['sequence']: r for r in audit.success_rows()}
    assert rows['rl-0-1']['first_success_return'] == 0.42 and rows['rl-0-1']['first_success_primitives'] == 7
    assert rows['rl-0-2']['runs_after_first'] == 1


def test_an_rl_sequence_that_first_failed_is_not_counted_as_an_rl_success():
    audit = ExperienceAudit(every=1000)
    episode(audit, 'rl-0-1', 'rl', False)
    episode(audit, 'rl-0-1#1', 'p_s', True)       # P_s kept a failure, and a later execution succeeded
    assert audit.success_summary()['rl_successes'] == 0
    assert audit.success_rows()[0]['found_by'] == 'rl'
    assert audit.first_success == {'env_steps': 4, 'source': 'p_s'}


def test_a_bag_without_a_success_has_no_first_success():
    audit = ExperienceAudit(every=1000)
    episode(audit, 'rl-0-1', 'rl', False)
    episode(audit, 'pd-1#1', 'p_d', False)
    assert audit.first_success is None


def test_the_operators_count_is_the_last_population_summary_s_and_older_bags_have_none():
    audit = ExperienceAudit(every=1000)
    base = dict(success_best=1.0, success_mean=0.5, development_best=0.2, success_size=3, development_size=4)
    audit.population(SimpleNamespace(**base))                       # recorded before the count existed
    assert audit.operators == {}
    for made, reached in (([4, 2], [0, 0]), ([9, 5], [2, 0])):
        audit.population(SimpleNamespace(**base, operators=['crossover', 'mutation_gauss'], offspring=made,
                                         successful_offspring=reached))
    assert audit.operators == {'crossover': {'offspring': 9, 'reached_goal': 2},
                               'mutation_gauss': {'offspring': 5, 'reached_goal': 0}}


def test_episodes_are_counted_per_source_by_how_they_ended():
    audit = ExperienceAudit(every=1000)
    episode(audit, 'rl-0-1', 'rl', True)
    episode(audit, 'rl-0-2', 'rl', False, lost=True)          # the object off the table: terminal, no goal
    episode(audit, 'rl-0-1#1', 'p_s', False, lost=True)
    episode(audit, 'rl-0-1#2', 'p_s', False)                  # ran to its end
    assert audit.ended == {'rl': {'goal': 1, 'lost': 1}, 'p_s': {'lost': 1, 'truncated': 1}}
