"""Integration: a robot performs an action in the full robot-cell Diagram, watched by the
camera pipeline, and the block-world library recognises it (diagrams/robot_cell.py).

CI runs one action per configuration (one per robot); ``pytest --full-matrix`` runs all
five actions for both robots in both configurations.
"""
import itertools

import pytest

from esec_drake.diagrams.robot_cell import load_scenario, simulate_action
from esec_drake.robot.action_plans import ACTIONS

CI_CASES = [("take_down", "left", "1"), ("hide", "right", "2")]
MATRIX = [c for c in itertools.product(ACTIONS, ("left", "right"), ("1", "2"))
          if c not in CI_CASES]


def _check(action, robot, config):
    run = simulate_action(load_scenario(), config, robot, action)
    assert run.success, run.reason
    assert run.object_error_m < 0.01
    assert run.esec.roles["H"] == "hand" and run.esec.roles["G"] == "table"
    assert run.esec.roles["1"] == load_scenario().targets(config, action).object
    # the grasp weld only corrects the last few millimetres between fingers and object
    assert all(offset < 0.015 for *_, offset in run.grasp_offsets)
    assert run.prediction is not None and run.prediction.action == action, run.prediction
    return run


@pytest.mark.camera
@pytest.mark.parametrize("action,robot,config", CI_CASES)
def test_action_succeeds_and_is_recognised(action, robot, config):
    _check(action, robot, config)


@pytest.mark.camera
@pytest.mark.full_matrix
@pytest.mark.parametrize("action,robot,config", MATRIX)
def test_full_matrix(action, robot, config):
    _check(action, robot, config)
