"""The robot-cell models (models/robot_cell): the iiwa14 against the published parameters,
the three-finger hand against esec_drake.robot.hand_geometry, the two directives files (names,
home pose, object layout) and a short SAP simulation in which the objects stay put."""
from __future__ import annotations

import functools
import json
import time
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from esec_drake.resources import models_folder, reference_file
from esec_drake.robot import hand_geometry as H

MODELS = Path(models_folder())
KIN = json.loads(Path(reference_file("iiwa14_kinematics.json")).read_text())
CONFIGS = ("config1", "config2")
ARMS = ("left_iiwa", "right_iiwa")
HANDS = ("left_hand", "right_hand")
BOXES = ("box_1", "box_2", "box_3", "box_4")
BLOCKS = ("block_1", "block_2", "block_3")
BOX_SIZE = np.array([0.09, 0.09, 0.065])
BLOCK_SIZE = np.array([0.05, 0.05, 0.05])
MIN_GAP = {"config1": 0.035, "config2": 0.035}  # free space between object footprints [m]: rows 0.13 m apart
ARM_JOINTS = tuple(f"iiwa_joint_{i}" for i in range(1, 8))
BASES = {"left_iiwa": RigidTransform([-0.60, 0, 0]),
         "right_iiwa": RigidTransform(RollPitchYaw(0, 0, np.pi), [0.60, 0, 0])}


@functools.lru_cache(maxsize=None)
def _build(config: str):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="sap"), builder)
    parser = Parser(plant)
    parser.package_map().PopulateFromFolder(str(MODELS))
    ProcessModelDirectives(
        LoadModelDirectives(str(MODELS / f"robot_cell/{config}.dmd.yaml")), plant, parser)
    plant.Finalize()
    diagram = builder.Build()
    return diagram, plant, scene_graph


@pytest.fixture(params=CONFIGS)
def cell(request):
    """(config, diagram, plant, scene_graph); built once per config and shared (read only
    except for contexts the tests make themselves)."""
    return (request.param, *_build(request.param))


def _body(plant, instance_name):
    instance = plant.GetModelInstanceByName(instance_name)
    return plant.GetBodyByName(instance_name.split("_")[0], instance)


def _moving_joint_names(plant, instance):
    joints = (plant.get_joint(j) for j in plant.GetJointIndices(instance))
    return [j.name() for j in joints if j.num_velocities() > 0]    # not the welds


def test_arm_joints_match_published_parameters(cell):
    _, _, plant, _ = cell
    for arm in ARMS:
        instance = plant.GetModelInstanceByName(arm)
        names = _moving_joint_names(plant, instance)
        assert names == list(ARM_JOINTS)
        assert plant.num_positions(instance) == 7 and plant.num_actuated_dofs(instance) == 7
        for spec in KIN["joints"]:
            joint = plant.GetJointByName(spec["name"], instance)
            assert joint.type_name() == "revolute"
            np.testing.assert_allclose(joint.position_lower_limits(), [spec["lower"]])
            np.testing.assert_allclose(joint.position_upper_limits(), [spec["upper"]])
            np.testing.assert_allclose(joint.velocity_upper_limits(), [spec["velocity"]])
            np.testing.assert_allclose(joint.velocity_lower_limits(), [-spec["velocity"]])
            np.testing.assert_allclose(joint.acceleration_upper_limits(), [spec["acceleration"]])
            np.testing.assert_allclose(joint.acceleration_lower_limits(), [-spec["acceleration"]])
            v = joint.velocity_start()
            assert plant.GetAccelerationUpperLimits()[v] == pytest.approx(spec["acceleration"])
            actuator = plant.GetJointActuatorByName(spec["name"], instance)
            assert actuator.effort_limit() == pytest.approx(spec["effort"])
            assert actuator.has_controller() and actuator.get_controller_gains().p > 0
            child = joint.child_body()
            link = KIN["links"][child.name()]
            assert child.default_mass() == pytest.approx(link["mass"])
            np.testing.assert_allclose(child.default_com(), link["com"], atol=1e-12)
        assert plant.GetFrameByName("iiwa_flange", instance).body().name() == "iiwa_link_7"


def test_hand_joints_frames_and_actuators(cell):
    _, _, plant, _ = cell
    for hand in HANDS:
        instance = plant.GetModelInstanceByName(hand)
        names = _moving_joint_names(plant, instance)
        assert names == list(H.JOINT_NAMES)
        assert plant.num_positions(instance) == 6 and plant.num_actuated_dofs(instance) == 6
        for name in H.JOINT_NAMES:
            actuator = plant.GetJointActuatorByName(name, instance)
            assert 5 <= actuator.effort_limit() <= 10 and actuator.has_controller()
            link = plant.GetBodyByName(name + "_link", instance)
            assert link.name() == name + "_link"
        grasp = plant.GetFrameByName("grasp", instance)
        assert grasp.body().name() == "palm"
        np.testing.assert_allclose(grasp.GetFixedPoseInBodyFrame().translation(),
                                   [0, 0, H.GRASP_Z])
        assert plant.GetBodyByName("palm", instance).default_mass() == pytest.approx(1.0)


def test_flange_forward_kinematics_at_zero(cell):
    _, _, plant, _ = cell
    context = plant.CreateDefaultContext()
    # the published chain composed by hand
    X = RigidTransform()
    for spec in KIN["joints"]:
        X = X.multiply(RigidTransform(RollPitchYaw(spec["rpy"]), spec["xyz"]))
    X = X.multiply(RigidTransform(KIN["flange_offset_from_link_7"]))
    height = 0.1575 + 0.2025 + 0.2045 + 0.2155 + 0.1845 + 0.2155 + 0.081 + 0.045
    np.testing.assert_allclose(X.translation(), [0, 0, height], atol=1e-9)
    for arm in ARMS:
        instance = plant.GetModelInstanceByName(arm)
        plant.SetPositions(context, instance, np.zeros(7))
        X_WF = plant.GetFrameByName("iiwa_flange", instance).CalcPoseInWorld(context)
        X_WF_expected = BASES[arm].multiply(X)
        np.testing.assert_allclose(X_WF.translation(), X_WF_expected.translation(), atol=1e-9)
        np.testing.assert_allclose(X_WF.rotation().matrix(), X_WF_expected.rotation().matrix(),
                                   atol=1e-9)
        X_WB = plant.GetFrameByName("iiwa_link_0", instance).CalcPoseInWorld(context)
        assert X_WB.IsNearlyEqualTo(BASES[arm], 1e-12)


def test_home_pose_within_limits_clear_and_pointing_down(cell):
    _, diagram, plant, scene_graph = cell
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    q = plant.GetPositions(plant_context)
    assert np.all(q >= plant.GetPositionLowerLimits()) and np.all(q <= plant.GetPositionUpperLimits())
    robot_bodies = set()
    for name in ARMS + HANDS:
        instance = plant.GetModelInstanceByName(name)
        robot_bodies |= {plant.get_body(b) for b in plant.GetBodyIndices(instance)}
    robot_geometry = {g for b in robot_bodies for g in plant.GetCollisionGeometriesForBody(b)}
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    close = [(query.inspector().GetName(d.id_A), query.inspector().GetName(d.id_B), d.distance)
             for d in query.ComputeSignedDistancePairwiseClosestPoints(max_distance=0.02)
             if d.id_A in robot_geometry or d.id_B in robot_geometry]
    assert not close, close
    for arm, hand, sign in (("left_iiwa", "left_hand", -1), ("right_iiwa", "right_hand", 1)):
        np.testing.assert_allclose(plant.GetPositions(plant_context, plant.GetModelInstanceByName(arm)),
                                   [0, -0.44, 0, -1.92, 0, 1.66, 0])
        hand_instance = plant.GetModelInstanceByName(hand)
        np.testing.assert_allclose(plant.GetPositions(plant_context, hand_instance),
                                   H.OPEN_FINGER_ANGLES)
        X_WG = plant.GetFrameByName("grasp", hand_instance).CalcPoseInWorld(plant_context)
        assert X_WG.rotation().col(2) @ [0, 0, -1] > 0.999          # pointing down
        for finger in H.FINGERS:    # fingertips: clear of the table and the object area
            tip = plant.GetFrameByName(f"finger_{finger}_tip", hand_instance)
            p = tip.CalcPoseInWorld(plant_context).translation()
            assert p[2] - H.FINGER_RADIUS >= 0.35, (hand, finger, p)
            assert sign * p[0] - H.FINGER_RADIUS >= 0.25, (hand, finger, p)


def test_objects_rest_apart_in_the_work_area(cell):
    config, _, plant, _ = cell
    context = plant.CreateDefaultContext()
    boxes = {}
    for name in BOXES + BLOCKS:
        X = plant.GetFreeBodyPose(context, _body(plant, name))
        assert X.rotation().IsNearlyIdentity(1e-12)
        size = BOX_SIZE if name.startswith("box") else BLOCK_SIZE
        p = X.translation()
        assert abs(p[0]) <= 0.15 and abs(p[1]) <= 0.30   # both arms reach it all
        boxes[name] = (p - size / 2, p + size / 2)
    # block_1 sits on box_1, everything else on the table
    lo1, hi1 = boxes["block_1"]
    assert lo1[2] == pytest.approx(boxes["box_1"][1][2], abs=1e-12)
    for name, (lo, hi) in boxes.items():
        if name != "block_1":
            assert lo[2] == pytest.approx(0.0, abs=1e-12), name
    names = [n for n in boxes if n != "block_1"]
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            separation = np.maximum(boxes[b][0] - boxes[a][1], boxes[a][0] - boxes[b][1])[:2]
            gap = np.linalg.norm(np.maximum(separation, 0))     # xy distance of the footprints
            assert gap >= MIN_GAP[config] - 1e-9, (a, b, gap)


@pytest.mark.parametrize("width", [0.04, 0.05, 0.07, 0.10])
def test_closed_fingers_touch_a_box_of_the_given_width(width):
    _, plant, _ = _build("config1")
    context = plant.CreateDefaultContext()
    instance = plant.GetModelInstanceByName("left_hand")
    angles = H.closed_finger_angles(width)
    assert np.all(angles[::2] >= H.PROXIMAL_LIMITS[0]) and np.all(angles[1::2] >= 0)
    plant.SetPositions(context, instance, angles)
    grasp = plant.GetFrameByName("grasp", instance)
    pads = []
    for finger, toward_axis in (("a", 1.0), ("b", -1.0), ("c", -1.0)):
        tip = plant.GetFrameByName(f"finger_{finger}_tip", instance)
        p = tip.CalcPose(context, grasp).translation() + [toward_axis * H.FINGER_RADIUS, 0, 0]
        pads.append(p)
    pads = np.array(pads)
    np.testing.assert_allclose(pads[:, 2], 0.0, atol=0.003)     # at the grasp frame height
    np.testing.assert_allclose(pads[:, 0], [-width / 2, width / 2, width / 2], atol=0.003)
    np.testing.assert_allclose(pads[1:, 1], [H.FINGER_Y, -H.FINGER_Y], atol=1e-9)


@pytest.mark.parametrize("config", CONFIGS)
def test_objects_stay_put_while_arms_hold_home(config):
    diagram, plant, _ = _build(config)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    tau_g = plant.CalcGravityGeneralizedForces(plant_context)
    u = -plant.MakeActuationMatrix().T @ tau_g           # gravity compensation at home
    for name in ARMS + HANDS:
        instance = plant.GetModelInstanceByName(name)
        q = plant.GetPositions(plant_context, instance)
        plant.get_desired_state_input_port(instance).FixValue(
            plant_context, np.concatenate([q, np.zeros_like(q)]))
        plant.get_actuation_input_port(instance).FixValue(
            plant_context, plant.GetActuationFromArray(instance, u))
    X0 = {n: plant.GetFreeBodyPose(plant_context, _body(plant, n)) for n in BOXES + BLOCKS}
    simulator = Simulator(diagram, context)
    start = time.perf_counter()
    simulator.AdvanceTo(1.5)
    print(f"{config}: 1.5 s simulated in {time.perf_counter() - start:.2f} s wall")
    for name, X_start in X0.items():
        X = plant.GetFreeBodyPose(plant_context, _body(plant, name))
        assert np.linalg.norm(X.translation() - X_start.translation()) < 0.002, name
        assert X_start.rotation().InvertAndCompose(X.rotation()).ToAngleAxis().angle() < 0.02
    p_block = plant.GetFreeBodyPose(plant_context, _body(plant, "block_1")).translation()
    p_box = plant.GetFreeBodyPose(plant_context, _body(plant, "box_1")).translation()
    assert np.linalg.norm(p_block[:2] - p_box[:2]) < 0.002
    assert p_block[2] - p_box[2] == pytest.approx(0.0325 + 0.025, abs=0.002)
    for arm in ARMS:
        instance = plant.GetModelInstanceByName(arm)
        v = plant.GetVelocities(plant_context, instance)
        assert np.abs(v).max() < 1e-3


def test_closed_finger_angles_domain_within_joint_limits():
    _, plant, _ = _build("config1")
    instance = plant.GetModelInstanceByName("right_hand")
    lower = np.concatenate([plant.GetJointByName(n, instance).position_lower_limits()
                            for n in H.JOINT_NAMES])
    upper = np.concatenate([plant.GetJointByName(n, instance).position_upper_limits()
                            for n in H.JOINT_NAMES])
    for width in np.linspace(H.MIN_WIDTH, H.MAX_WIDTH, 25):
        q = H.closed_finger_angles(width)
        assert np.all(q >= lower) and np.all(q <= upper), width
    with pytest.raises(ValueError):
        H.closed_finger_angles(H.MAX_WIDTH + 0.01)
    assert np.all(H.OPEN_FINGER_ANGLES >= lower) and np.all(H.OPEN_FINGER_ANGLES <= upper)


def test_the_box_is_drawn_as_its_collision_plates():
    """box_shell.obj (the box's one visual) is what make_box_shell.py writes from the
    box's collision plates, and spans the box's outer size."""
    import importlib.util
    path = MODELS / "robot_cell/make_box_shell.py"
    spec = importlib.util.spec_from_file_location("make_box_shell", path)
    shell = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(shell)
    plates = shell.collision_plates()
    assert len(plates) == 5
    text = shell.shell_obj(plates)
    assert (MODELS / "robot_cell/box_shell.obj").read_text() == text
    vertices = np.array([[float(v) for v in line.split()[1:]]
                         for line in text.splitlines() if line.startswith("v ")])
    np.testing.assert_allclose(vertices.max(axis=0) - vertices.min(axis=0), BOX_SIZE, atol=1e-9)


def test_the_cameras_cylinders_are_prisms_of_the_circles_area():
    """prism16.obj is what make_prism.py writes: 16 sides of the unit circle's area,
    height 1; the robots show the camera no cylinder (every one it renders is the prism,
    scaled to the cylinder's radius and length)."""
    import importlib.util
    import math
    import re
    path = MODELS / "robot_cell/make_prism.py"
    spec = importlib.util.spec_from_file_location("make_prism", path)
    prism = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(prism)
    text = prism.prism_obj()
    assert (MODELS / "robot_cell/prism16.obj").read_text() == text
    corners = np.array([[float(v) for v in line.split()[1:]]
                        for line in text.splitlines() if line.startswith("v ")])
    assert len(corners) == 32 and sum(line.startswith("f ") for line in text.splitlines()) == 60
    bottom = corners[corners[:, 2] < 0][:, :2]
    area = 0.5 * abs(np.dot(bottom[:, 0], np.roll(bottom[:, 1], 1))
                     - np.dot(bottom[:, 1], np.roll(bottom[:, 0], 1)))
    assert area == pytest.approx(math.pi, rel=1e-5)
    np.testing.assert_allclose(corners[:, 2].max() - corners[:, 2].min(), 1.0)
    for sdf in ("iiwa14.sdf", "three_finger_hand.sdf"):
        for visual in re.findall(r"<visual name=.*?</visual>", (MODELS / "robot_cell" / sdf).read_text(),
                                 flags=re.S):
            if 'perception_properties enabled="false"' not in visual:
                assert "<cylinder>" not in visual, (sdf, visual[:60])
