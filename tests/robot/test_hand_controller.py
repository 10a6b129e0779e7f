"""Finger set-points from an aperture command (esec_drake.robot.hand_controller)."""
import numpy as np
import pytest

from esec_drake.robot import hand_geometry as H
from esec_drake.robot.action_plans import OPEN_APERTURE
from esec_drake.robot.hand_controller import WIDEST_GRASP, HandController, finger_angles
from esec_drake.robot.hand_geometry import OPEN_FINGER_ANGLES, closed_finger_angles


def pad_distance(angles) -> float:
    """Thumb pad to finger b's pad along the palm's x (m), by the fingers' planar forward
    kinematics (hand_geometry's module docstring; test_robot_models checks the closed
    angles against the SDF): each pad lies ``u`` inwards of its knuckle, u = L1 sin(p) +
    (L2 - r) sin(p + d) + r."""
    def inward(proximal, distal):
        return (H.PROXIMAL_LENGTH * np.sin(proximal)
                + H.TIP_CENTRE * np.sin(proximal + distal) + H.FINGER_RADIUS)
    return 2 * H.KNUCKLE_X - inward(angles[0], angles[1]) - inward(angles[2], angles[3])


def test_open_aperture_gives_the_open_hand():
    np.testing.assert_array_equal(finger_angles(OPEN_APERTURE), OPEN_FINGER_ANGLES)
    np.testing.assert_array_equal(finger_angles(OPEN_APERTURE + 0.05), OPEN_FINGER_ANGLES)


@pytest.mark.parametrize("w", [0.0, 0.01, 0.044, 0.05, 0.084, 0.1, 0.119, WIDEST_GRASP])
def test_grasp_widths_give_the_closed_angles(w):
    np.testing.assert_array_equal(finger_angles(w), closed_finger_angles(w))


def test_negative_aperture_is_a_closed_hand():
    np.testing.assert_array_equal(finger_angles(-0.01), closed_finger_angles(0.0))


def test_all_three_fingers_alike():
    for w in np.linspace(0.0, 0.16, 33):
        a = finger_angles(w)
        np.testing.assert_array_equal(a[0:2], a[2:4])
        np.testing.assert_array_equal(a[0:2], a[4:6])


def test_continuous_across_the_widest_grasp_and_the_open_hand():
    for edge in (WIDEST_GRASP, OPEN_APERTURE):
        np.testing.assert_allclose(finger_angles(edge - 1e-9), finger_angles(edge + 1e-9),
                                   atol=1e-7)
    w = np.linspace(0.0, OPEN_APERTURE, 3001)
    angles = np.array([finger_angles(x) for x in w])
    assert np.abs(np.diff(angles, axis=0)).max() < 2e-3   # 5e-5 m steps


def test_monotonicity_between_004_and_015():
    """What is true: the distal angle falls all the way from 0.04 to the open hand
    (the fingers straighten); the proximal angle falls (turns outwards) up to the widest
    grasp and rises again from there to the open hand's -0.35 rad (it has its minimum,
    a kink, at 0.12); the pads' distance grows all the way (blending is monotone in
    what the aperture means)."""
    w = np.linspace(0.04, OPEN_APERTURE, 2201)
    angles = np.array([finger_angles(x) for x in w])
    proximal, distal = angles[:, 0], angles[:, 1]
    assert np.all(np.diff(distal) < 0)
    below = w <= WIDEST_GRASP + 1e-12
    assert np.all(np.diff(proximal[below]) < 0)
    assert np.all(np.diff(proximal[~below]) > 0)
    assert proximal.argmin() == np.flatnonzero(below)[-1]
    assert not (np.all(np.diff(proximal) <= 0) or np.all(np.diff(proximal) >= 0))
    width = np.array([pad_distance(a) for a in angles])
    assert np.all(np.diff(width) > 0)
    # the blend stays close to the commanded pad distance (1.5 mm)
    np.testing.assert_allclose(width, w, atol=1.5e-3)


def derivative(w, h=1e-6):
    return (finger_angles(w + h) - finger_angles(w - h)) / (2 * h)


@pytest.mark.parametrize("aperture,rate", [(0.07, -0.05), (0.135, 0.04), (0.044, 0.0),
                                           (0.10, 0.02)])
def test_hand_controller_output(aperture, rate):
    controller = HandController()
    context = controller.CreateDefaultContext()
    controller.get_input_port(0).FixValue(context, [aperture, rate])
    out = controller.get_output_port(0).Eval(context)
    assert out.shape == (12,)
    np.testing.assert_allclose(out[:6], finger_angles(aperture), atol=1e-12)
    np.testing.assert_allclose(out[6:], derivative(aperture) * rate, rtol=1e-4, atol=1e-9)


def test_hand_controller_open_hand_at_rest():
    controller = HandController()
    context = controller.CreateDefaultContext()
    controller.get_input_port(0).FixValue(context, [OPEN_APERTURE + 0.01, 0.0])
    out = controller.get_output_port(0).Eval(context)
    np.testing.assert_array_equal(out, np.concatenate([OPEN_FINGER_ANGLES, np.zeros(6)]))


def test_hand_controller_ports():
    controller = HandController()
    assert controller.get_input_port(0).get_name() == "hand_command"
    assert controller.get_input_port(0).size() == 2
    assert controller.get_output_port(0).get_name() == "desired_state"
