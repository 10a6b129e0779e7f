"""The game's timing rule on hand-worked timelines (esec_drake.game.timing)."""
import numpy as np
import pytest

from esec_drake.game.timing import completion_time, next_start, percent_time_saved, schedule


def test_without_prediction_actions_follow_each_other():
    d = np.array([11.7, 13.8, 12.5, 12.7, 12.0])
    starts, ends = schedule(d, d)
    np.testing.assert_allclose(starts, np.concatenate([[0], np.cumsum(d)[:-1]]))
    assert completion_time(d, d) == pytest.approx(d.sum())


def test_waits_for_own_previous_action():
    """All 10 s long, all predicted after 2 s. Agent 1 predicts action 1 at 4 s but is
    still busy with action 0 until 10 s: it starts action 2 at 10 s, and so on.
        a0 agent1 0-10 | a1 agent2 2-12 | a2 agent1 10-20 (waits 6 s)
        a3 agent2 12-22 (predicted at 12, free at 12) | a4 agent1 20-30 (waits 6 s)"""
    starts, ends = schedule(np.full(5, 10.0), np.full(5, 2.0))
    np.testing.assert_allclose(starts, [0, 2, 10, 12, 20])
    np.testing.assert_allclose(ends, [10, 12, 20, 22, 30])


def test_mixed_timeline():
    """durations 4, 12, 3, 6, 5; predicted 1, 10, 2, 3, 1 s after each start:
        a0 0-4; a1 1-13; a2 max(1+10, 4) = 11-14; a3 max(11+2, 13) = 13-19;
        a4 max(13+3, 14) = 16-21."""
    starts, ends = schedule([4, 12, 3, 6, 5], [1, 10, 2, 3, 1])
    np.testing.assert_allclose(starts, [0, 1, 11, 13, 16])
    assert completion_time([4, 12, 3, 6, 5], [1, 10, 2, 3, 1]) == pytest.approx(21)


def test_completion_is_the_last_action_to_end_not_the_last_in_order():
    """A long fourth action outlasts the fifth: a3 3-33, a4 4-6; done at 33."""
    d, trig = [2, 2, 2, 30, 2], [1, 1, 1, 1, 1]
    assert schedule(d, trig)[1][-1] == pytest.approx(6)
    assert completion_time(d, trig) == pytest.approx(33)


def test_prediction_after_the_end_counts_as_the_end():
    late = schedule([5, 5], [9, 9])
    on_time = schedule([5, 5], [5, 5])
    np.testing.assert_allclose(late[0], on_time[0])


def test_vectorised_over_leading_axes():
    d = np.array([[10.0] * 5, [4, 12, 3, 6, 5]])
    trig = np.array([[2.0] * 5, [1, 10, 2, 3, 1]])
    np.testing.assert_allclose(completion_time(d[None], trig[None])[0], [30, 21])


def test_next_start_is_the_shared_rule():
    assert next_start(3.0, 8.3, 11.7) == pytest.approx(11.7)   # own action not finished
    assert next_start(3.0, 8.3, 5.0) == pytest.approx(11.3)    # starts at the prediction


def test_percent_time_saved_on_means():
    assert percent_time_saved([30, 40], [60, 80]) == pytest.approx(50.0)


def test_bad_input():
    with pytest.raises(ValueError):
        schedule([1, 2], [1])
    with pytest.raises(ValueError):
        schedule([1, 0], [1, 0])
