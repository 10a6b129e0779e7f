"""Kinematics of the three-finger hand (models/robot_cell/three_finger_hand.sdf).

The constants below are the single source of the hand's dimensions: the SDF is written
by hand with the same numbers and tests/robot/test_robot_models.py checks the two against each
other with a Drake plant. Change them together.

Palm frame P (model ``three_finger_hand``, link ``palm``): origin on the arm flange, +z
pointing away from the arm along the palm axis, +x towards the two fingers b and c, the
thumb a at -x. Every finger is a planar two-link chain whose joint axes are parallel to
P's y axis; in its closing plane it has

- a knuckle (proximal joint) at height ``KNUCKLE_Z`` and at distance ``KNUCKLE_X`` from
  the palm axis: thumb a at (-KNUCKLE_X, 0), fingers b, c at (+KNUCKLE_X, +/-FINGER_Y);
- a proximal link of length ``PROXIMAL_LENGTH`` (knuckle to distal joint) and a distal
  link of length ``DISTAL_LENGTH`` (distal joint to the tip), both capsules of radius
  ``FINGER_RADIUS`` (0.02 thick);
- angle convention: 0 = straight along +z, a positive proximal or distal angle turns the
  finger towards the palm axis.

The fingertip is the distal capsule's end sphere, centred ``DISTAL_LENGTH -
FINGER_RADIUS`` along the distal link; its *pad point* is the point of that sphere
nearest the object, i.e. the tip centre moved by ``FINGER_RADIUS`` towards the palm axis
(along P's x). ``closed_finger_angles(w)`` puts the three pad points on the two faces
x = -w/2 (thumb) and x = +w/2 (fingers b, c) of a box centred on the palm axis, all at
the height of the ``grasp`` frame, z = ``GRASP_Z``. The three fingers have the same
angles because the knuckles are symmetric about the plane x = 0.
"""
from __future__ import annotations

import numpy as np

PALM_RADIUS = 0.045
PALM_HEIGHT = 0.08
PALM_MASS = 1.0
KNUCKLE_X = 0.030          # |x| of every knuckle axis (thumb at -x, fingers b, c at +x)
FINGER_Y = 0.022           # fingers b, c at y = +FINGER_Y, -FINGER_Y (thumb at y = 0)
KNUCKLE_Z = 0.090          # height of the proximal joint axes above the palm origin
PROXIMAL_LENGTH = 0.085
DISTAL_LENGTH = 0.085
FINGER_RADIUS = 0.010      # capsule radius of both finger links (0.02 thick)
TIP_CENTRE = DISTAL_LENGTH - FINGER_RADIUS   # fingertip sphere centre along the distal link
GRASP_Z = 0.240            # grasp frame height above the palm origin (on the palm axis)

FINGERS = ("a", "b", "c")
JOINT_NAMES = tuple(f"finger_{f}_{j}" for f in FINGERS for j in ("proximal", "distal"))
PROXIMAL_LIMITS = (-0.6, 1.4)
DISTAL_LIMITS = (0.0, 1.4)

OPEN_FINGER_ANGLES = np.array([-0.35, 0.0] * 3)
"""Open hand, order (a_prox, a_dist, b_prox, b_dist, c_prox, c_dist): all fingers
straight and spread 0.35 rad outwards; the pads are then 0.150 m apart."""

MIN_WIDTH, MAX_WIDTH = 0.0, 0.12   # closed_finger_angles domain (all within the joint limits)


def finger_joint_angles(width: float, z: float = GRASP_Z) -> tuple[float, float]:
    """(proximal, distal) putting a pad point at half-width width/2 from the palm axis,
    height z; the elbow-out (distal >= 0) solution of the planar two-link inverse
    kinematics of the fingertip sphere centre."""
    u = KNUCKLE_X - (width / 2 + FINGER_RADIUS)      # tip centre: inward from knuckle
    h = z - KNUCKLE_Z
    d2 = u * u + h * h
    c = (d2 - PROXIMAL_LENGTH**2 - TIP_CENTRE**2) / (2 * PROXIMAL_LENGTH * TIP_CENTRE)
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"width {width} at z {z} is out of the fingers' reach")
    distal = float(np.arccos(c))
    proximal = float(np.arctan2(u, h) - np.arctan2(TIP_CENTRE * np.sin(distal),
                                                   PROXIMAL_LENGTH + TIP_CENTRE * np.cos(distal)))
    return proximal, distal


def closed_finger_angles(width: float) -> np.ndarray:
    """(6,) joint angles (a_prox, a_dist, b_prox, b_dist, c_prox, c_dist) [rad] with the
    pad points touching the faces of a box of width ``width`` [m] (thumb pad to the
    opposing fingers' pads, along P's x) centred on the palm axis at the grasp frame's
    height. Valid for 0 <= width <= 0.12 (ValueError outside); command a slightly smaller
    width than the object's to squeeze it.

    Examples (rad): w = 0.04 -> (-0.333, 0.712), 0.05 -> (-0.365, 0.709),
    0.07 -> (-0.420, 0.685), 0.10 -> (-0.476, 0.596) for every finger.
    """
    if not MIN_WIDTH <= width <= MAX_WIDTH:
        raise ValueError(f"width {width} outside [{MIN_WIDTH}, {MAX_WIDTH}] m")
    proximal, distal = finger_joint_angles(width)
    return np.array([proximal, distal] * 3)
