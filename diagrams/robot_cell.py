"""The robot cell (the paper's robot experiment, Figure 8) as one Drake Diagram.

    per robot:  command -> DmpTrajectorySource -> arm desired state -> plant (SAP PD)
                                                -> hand command -> HandController -> plant
                plant arm state -> InverseDynamics (gravity compensation) -> arm actuation
    SceneGraph -> RgbdSensor -> ObjectPerception -> Relations -> EsecAccumulator -> Predictor
                  (or GeometryOracle)       `-> observations -> every DmpTrajectorySource
    Simulator monitor: GraspMonitor switches the hand-object welds, ends a run on a fault.

Two KUKA iiwa14 arms with three-finger hands face each other over a table with three
blocks and four bottomless boxes (models/robot_cell/, model directives per initial
configuration). The arms' joints are PD-controlled by SAP (gains in the SDF) with the
gravity torques of a controller model (the arm with the hand as one rigid body) fed
forward; the fingers are PD-controlled to HandController's set-points. The ESEC chain
watches one robot's hand (``watched``: its hand is H); the other robot's bodies and
both arms are background to the camera.

A scenario is typed YAML (sequences/scenes/robot_cell.yaml) read with yaml_load_typed.
"""
import dataclasses
import functools
import os
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig  # noqa: F401
from pydrake.multibody.tree import FixedOffsetFrame
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from pydrake.systems.sensors import CameraConfig

from esec_drake.diagrams.block_world import frame_scene, local_meshcat, write_diagram_svg
from esec_drake.diagrams.esec_pipeline import (
    DepthNoiseConfig,
    EsecChain,
    add_esec_chain,
    add_perception,
)
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.output_files import write_text
from esec_drake.perception.observations import GROUND, HAND, OBJECT
from esec_drake.prediction.predictor import Predictor
from esec_drake.resources import models_folder, resolve_model_url, scene_file
from esec_drake.robot.action_plans import ACTIONS, MotionParams, check_targets
from esec_drake.robot.commands import ActionTargets, RobotCommand
from esec_drake.robot.dmp_trajectory_source import DmpTrajectorySource, hand_down
from esec_drake.robot.grasp_monitor import GraspMonitor, MonitoredRobot, declare_grasp_welds
from esec_drake.robot.hand_controller import HandController
from esec_drake.scenario_files import ScenarioError, load_typed

SCENARIO = scene_file("scenes/robot_cell.yaml")
# Where a recording's viewer starts (world frame, metres): in front of the table (1.4 m x
# 0.9 m, its top the plane z = 0) and above it, far enough back to see both arms (bases at
# x = -/+0.6 m, up to about 1.1 m high), looking at the table's centre between them.
RECORDING_CAMERA = (0.25, -1.75, 1.15)
RECORDING_TARGET = (0.0, 0.0, 0.15)


@dataclass
class RobotConfig:
    """One robot: its arm and hand model instances (from the directives) and heading,
    the yaw (degrees) it faces."""

    arm: str = "left_iiwa"
    hand: str = "left_hand"
    heading_deg: float = 0.0


@dataclass
class TargetsConfig:
    """An action's objects in a configuration (see systems.port_types.ActionTargets)."""

    object: str = ""
    onto: str = ""
    to: list[float] = field(default_factory=list)
    by: list[float] = field(default_factory=list)

    def targets(self) -> ActionTargets:
        return ActionTargets(self.object, self.onto, tuple(self.to), tuple(self.by))


@dataclass
class CellConfiguration:
    """An initial configuration (Figure 8): the model directives (table, arms, hands,
    objects), the objects the ESEC watches and each action's objects."""

    directives: str = ""
    objects: list[str] = field(default_factory=list)
    actions: dict[str, TargetsConfig] = field(default_factory=dict)


@dataclass
class RobotCellScenario:
    """Everything about a robot-cell run except what the robots are told to do."""

    configurations: dict[str, CellConfiguration] = field(default_factory=dict)
    robots: dict[str, RobotConfig] = field(default_factory=dict)
    plant: MultibodyPlantConfig = field(default_factory=MultibodyPlantConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    perception: str = "camera"
    noise: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)
    relations: RelationParams = field(default_factory=RelationParams)
    motion: MotionParams = field(default_factory=MotionParams)
    grasp_tolerance: float = 0.015
    library: str = ""

    def configuration(self, name: str) -> CellConfiguration:
        if name not in self.configurations:
            raise ValueError(f"unknown config {name!r}; valid: {', '.join(self.configurations)}")
        return self.configurations[name]

    def robot(self, name: str) -> RobotConfig:
        if name not in self.robots:
            raise ValueError(f"unknown robot {name!r}; valid: {', '.join(self.robots)}")
        return self.robots[name]

    def targets(self, config: str, action: str) -> ActionTargets:
        if action not in ACTIONS:
            raise ValueError(f"unknown action {action!r}; valid: {', '.join(ACTIONS)}")
        actions = self.configuration(config).actions
        if action not in actions:
            raise ValueError(f"config {config} has no objects for {action}")
        targets = actions[action].targets()
        check_targets(action, targets)
        return targets


class CellBuildError(ValueError):
    """The robot cell's Diagram cannot be built from its scenario (a model, a camera or
    plant setting Drake refuses): one line, before anything is simulated."""


def one_line(error: Exception) -> str:
    """An exception's message on one line (Drake's span several)."""
    return " ".join(str(error).split()) or type(error).__name__


def raises_cell_build_error(build):
    """``build`` (a Diagram builder) with what Drake or our Systems refuse while building
    (a model that does not exist, a camera setting) raised as one-line CellBuildErrors."""
    @functools.wraps(build)
    def wrapped(*args, **kwargs):
        try:
            return build(*args, **kwargs)
        except (CellBuildError, ScenarioError):
            raise
        except (RuntimeError, ValueError, ArithmeticError, TypeError) as e:
            raise CellBuildError(one_line(e)) from e
    return wrapped


def load_scenario(path: str = SCENARIO, **overrides) -> RobotCellScenario:
    """The robot-cell scenario file (ScenarioError, one line naming file and field, on a
    mistake in it)."""
    scenario = dataclasses.replace(load_typed(RobotCellScenario, path), **overrides)
    check_cell(path, scenario)
    return scenario


def check_cell(path: str, scenario: RobotCellScenario) -> None:
    """The ranges of a cell scenario's own values (kinds are load_typed's; what only Drake
    can judge, such as the models, is found when the Diagram is built: CellBuildError)."""
    def bad(field, problem):
        raise ScenarioError(path, field, problem)

    if scenario.perception not in ("camera", "oracle"):
        bad("perception", f"unknown perception {scenario.perception!r}; valid: camera, oracle")
    if not scenario.grasp_tolerance > 0:
        bad("grasp_tolerance", f"must be > 0 m, got {scenario.grasp_tolerance}")
    motion = scenario.motion
    for name in ("average_speed", "sample_spacing"):
        if not getattr(motion, name) > 0:
            bad(f"motion.{name}", f"must be > 0, got {getattr(motion, name)}")
    for name in ("min_piece_seconds", "open_seconds", "close_seconds"):
        if not getattr(motion, name) >= 0:
            bad(f"motion.{name}", f"must be >= 0 s, got {getattr(motion, name)}")
    if not scenario.camera.fps > 0:
        bad("camera.fps", f"must be > 0, got {scenario.camera.fps}")
    if not scenario.plant.time_step > 0:
        bad("plant.time_step", f"must be > 0 s (a discrete plant), got {scenario.plant.time_step}")
    if not scenario.noise.sigma_m >= 0:
        bad("noise.sigma_m", f"must be >= 0 m, got {scenario.noise.sigma_m}")
    if not 0 <= scenario.noise.dropout <= 1:
        bad("noise.dropout", f"must be in [0, 1], got {scenario.noise.dropout}")
    for name, config in scenario.configurations.items():
        if not config.directives:
            bad(f"configurations.{name}.directives", "missing: the models of the cell")
        if not config.objects:
            bad(f"configurations.{name}.objects", "no objects to watch")
    if scenario.library:
        from esec_drake.prediction.library import library_paths
        for file in library_paths(scenario.library).values():
            if not os.path.isfile(file):
                bad("library", f"{file}: no such library file")


@dataclass
class RobotHandles:
    """What a runner needs of one robot in the built Diagram."""

    name: str
    arm: object
    hand: object
    source: DmpTrajectorySource
    grasp_frame: object


@dataclass
class RobotCell:
    """A built robot-cell Diagram and its handles."""

    diagram: object
    plant: MultibodyPlant
    scene_graph: object
    robots: dict
    chain: EsecChain
    predictor: Predictor | None
    perception: object
    monitor: GraspMonitor
    object_bodies: dict
    names: tuple
    meshcat: Meshcat | None
    visualizer: MeshcatVisualizer | None
    robot_models: list  # kept alive: the robots' Systems point to them


def robot_model(plant, arm, hand, plant_context) -> MultibodyPlant:
    """One robot as its controller knows it: the arm on its base, the hand as one rigid
    body on its flange (finger motion changes the model negligibly) and its ``grasp``
    frame. It serves gravity compensation, IK and the hand's forward kinematics (the
    cell's plant carries the grasp welds, which IK would treat as constraints)."""
    model_plant = MultibodyPlant(0.0)
    parser = Parser(model_plant)
    parser.package_map().PopulateFromFolder(models_folder())
    (model,) = parser.AddModels(os.path.join(models_folder(), "robot_cell", "iiwa14.sdf"))
    base = plant.GetFrameByName("iiwa_link_0", arm)
    model_plant.WeldFrames(model_plant.world_frame(), model_plant.GetFrameByName("iiwa_link_0", model),
                           base.CalcPoseInWorld(plant_context))
    palm = plant.GetBodyByName("palm", hand)
    M = plant.CalcSpatialInertia(plant_context, palm.body_frame(), plant.GetBodyIndices(hand))
    lumped = model_plant.AddRigidBody("hand", model, M)
    model_plant.WeldFrames(model_plant.GetFrameByName("iiwa_flange", model), lumped.body_frame())
    grasp = plant.GetFrameByName("grasp", hand)
    model_plant.AddFrame(FixedOffsetFrame("grasp", lumped.body_frame(), grasp.GetFixedPoseInBodyFrame()))
    model_plant.mutable_gravity_field().set_gravity_vector(plant.gravity_field().gravity_vector())
    model_plant.Finalize()
    return model_plant


@dataclass
class CellPlant:
    """The cell's finalized plant and what the builders need of it."""

    plant: MultibodyPlant
    scene_graph: object
    object_bodies: dict
    welds: dict            # robot -> object -> weld constraint id
    objects: tuple


def add_cell_plant(builder, scenario: RobotCellScenario, config: str) -> CellPlant:
    """The plant of configuration ``config``, with a (switched-off) grasp weld for every
    hand and object."""
    cell_config = scenario.configuration(config)
    plant, scene_graph = AddMultibodyPlant(scenario.plant, builder)
    parser = Parser(plant)
    parser.package_map().PopulateFromFolder(models_folder())
    ProcessModelDirectives(LoadModelDirectives(resolve_model_url(parser, cell_config.directives)),
                           plant, parser)
    object_bodies = {}
    for name in cell_config.objects:
        if not plant.HasModelInstanceNamed(name):
            raise ValueError(f"config {config}: no object {name!r} in {cell_config.directives}")
        (index,) = plant.GetBodyIndices(plant.GetModelInstanceByName(name))
        object_bodies[name] = plant.get_body(index)
    welds = {}
    for name, robot in scenario.robots.items():
        hand = plant.GetModelInstanceByName(robot.hand)
        grasp = plant.GetFrameByName("grasp", hand)
        welds[name] = declare_grasp_welds(
            plant, plant.GetBodyByName("palm", hand), grasp.GetFixedPoseInBodyFrame(),
            hand_down(np.radians(robot.heading_deg)).ToRotationMatrix(), object_bodies)
    plant.Finalize()
    return CellPlant(plant, scene_graph, object_bodies, welds, tuple(cell_config.objects))


@dataclass
class Watcher:
    """A camera pipeline with one robot's hand as H ("hand"), or several robots' hands
    (rows ``hand_name(robot)``; ``chain_view`` picks one)."""

    perception: object
    sensor: object
    view: object
    names: tuple
    kinds: tuple

    def chain_view(self, robot: str) -> tuple[tuple[int, ...], tuple[str, ...], tuple[str, ...]]:
        """(rows, names, kinds) of what a chain watching ``robot`` reads: its hand, as
        "hand", then the table and the objects (the other hands are left out)."""
        hand = self.names.index(hand_name(robot) if hand_name(robot) in self.names else "hand")
        rows = (hand,) + tuple(i for i, k in enumerate(self.kinds) if k != HAND)
        return rows, ("hand",) + tuple(self.names[i] for i in rows[1:]), tuple(self.kinds[i] for i in rows)


def hand_name(robot: str) -> str:
    """The row of robot ``robot``'s hand in a Watcher of several hands."""
    return f"{robot}_hand"


def add_watcher(builder, cell: CellPlant, scenario: RobotCellScenario, watched) -> Watcher:
    """Perception of the cell's objects with robot ``watched``'s hand as H (the other
    robot and both arms are background). ``watched`` may name several robots (a
    sequence): each hand is then a row of its own, ``hand_name(robot)``, for Systems that
    choose one of them (ObservationGate)."""
    plant = cell.plant
    robots = (watched,) if isinstance(watched, str) else tuple(watched)
    hands = ("hand",) if len(robots) == 1 else tuple(hand_name(r) for r in robots)
    hand_bodies = {h: [plant.get_body(i) for i in plant.GetBodyIndices(
        plant.GetModelInstanceByName(scenario.robot(r).hand))] for h, r in zip(hands, robots)}
    table = plant.GetModelInstanceByName("table")
    names = (*hands, "table", *cell.objects)
    kinds = (HAND,) * len(hands) + (GROUND,) + (OBJECT,) * len(cell.objects)
    bodies = {**hand_bodies,
              "table": [plant.get_body(i) for i in plant.GetBodyIndices(table)],
              **{n: [b] for n, b in cell.object_bodies.items()}}
    perception, sensor, view = add_perception(builder, plant, cell.scene_graph, scenario.camera,
                                              scenario.perception, names, kinds, bodies,
                                              scenario.noise, scenario.relations)
    return Watcher(perception, sensor, view, names, kinds)


def add_predictor(builder, scenario: RobotCellScenario, esec_port, mode: str = "esec",
                  name: str = "predictor", classes=None) -> Predictor:
    """A Predictor with the block-world library (``scenario.library``, ESEC or SEC),
    restricted to ``classes`` when given (its calibrated thresholds are kept)."""
    from esec_drake.prediction.library import load_library
    library = load_library(scenario.library, mode)
    if classes is not None:
        unknown = set(classes) - set(library.classes)
        if unknown:
            raise ValueError(f"the library has no class {', '.join(sorted(unknown))}")
        keep = tuple(c for c in library.classes if c in classes)
        library = dataclasses.replace(library, classes=keep,
                                      templates={c: library.templates[c] for c in keep})
    predictor = builder.AddNamedSystem(name, Predictor(library, scenario.camera.fps))
    builder.Connect(esec_port, predictor.get_input_port(0))
    return predictor


def add_robots(builder, cell: CellPlant, scenario: RobotCellScenario, observations_port,
               commands: dict):
    """Both robots: DMP source, gravity compensation, hand controller, command. Returns
    (handles by name, the monitor's view of them, the robot models kept alive)."""
    plant = cell.plant
    default_context = plant.CreateDefaultContext()
    robots, monitored, model_plants = {}, [], []
    for name, robot in scenario.robots.items():
        arm = plant.GetModelInstanceByName(robot.arm)
        hand = plant.GetModelInstanceByName(robot.hand)
        grasp = plant.GetFrameByName("grasp", hand)
        q_home = plant.GetPositions(default_context, arm)
        model_plant = robot_model(plant, arm, hand, default_context)
        model_plants.append(model_plant)  # the Systems below only point to it
        source = builder.AddNamedSystem(f"{name}_dmp_source", DmpTrajectorySource(
            model_plant, np.radians(robot.heading_deg), q_home, scenario.motion))
        builder.Connect(source.GetOutputPort("arm_desired_state"),
                        plant.get_desired_state_input_port(arm))
        builder.Connect(plant.get_state_output_port(arm), source.GetInputPort("arm_state"))
        builder.Connect(observations_port, source.GetInputPort("observations"))
        gravity = builder.AddNamedSystem(f"{name}_gravity_compensation", InverseDynamics(
            model_plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
        builder.Connect(plant.get_state_output_port(arm), gravity.get_input_port_estimated_state())
        builder.Connect(gravity.get_output_port_generalized_force(), plant.get_actuation_input_port(arm))
        fingers = builder.AddNamedSystem(f"{name}_hand_controller", HandController())
        builder.Connect(source.GetOutputPort("hand_command"), fingers.get_input_port(0))
        builder.Connect(fingers.get_output_port(0), plant.get_desired_state_input_port(hand))
        zero = builder.AddNamedSystem(f"{name}_hand_feedforward",
                                      ConstantVectorSource(np.zeros(plant.num_actuated_dofs(hand))))
        builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(hand))
        command = commands.get(name, RobotCommand())
        if isinstance(command, RobotCommand):
            command = builder.AddNamedSystem(f"{name}_command", ConstantValueSource(
                AbstractValue.Make(command))).get_output_port()
        builder.Connect(command, source.GetInputPort("command"))
        robots[name] = RobotHandles(name, arm, hand, source, grasp)
        arm_q = [plant.get_joint(j).position_start() for j in plant.GetJointIndices(arm)
                 if plant.get_joint(j).num_positions() == 1]
        monitored.append(MonitoredRobot(name, source, grasp, cell.welds[name], arm,
                                        plant.GetPositionLowerLimits()[arm_q],
                                        plant.GetPositionUpperLimits()[arm_q]))
    return robots, monitored, model_plants


def add_visualizer(builder, cell: CellPlant, scenario: RobotCellScenario, meshcat):
    """Visualise the cell in ``meshcat`` (if given), its viewer framing the table."""
    if meshcat is None:
        return None
    frame_scene(meshcat, RECORDING_CAMERA, RECORDING_TARGET)
    return MeshcatVisualizer.AddToBuilder(
        builder, cell.scene_graph, meshcat,
        MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1.0 / scenario.camera.fps))


@raises_cell_build_error
def build_robot_cell(scenario: RobotCellScenario, config: str, watched: str,
                     commands: dict | None = None, meshcat: Meshcat | None = None,
                     predict: bool = True) -> RobotCell:
    """Build the Diagram of configuration ``config`` with the ESEC chain watching robot
    ``watched``'s hand. ``commands`` maps robot name -> RobotCommand (a constant
    command; robots without one stay idle) or -> an output port that supplies them."""
    scenario.robot(watched)
    commands = commands or {}
    for name in commands:
        scenario.robot(name)
    builder = DiagramBuilder()
    cell = add_cell_plant(builder, scenario, config)
    watcher = add_watcher(builder, cell, scenario, watched)
    chain = add_esec_chain(builder, watcher.perception.GetOutputPort("observations"),
                           watcher.names, watcher.kinds, watcher.view, scenario.relations,
                           scenario.camera.fps)
    predictor = (add_predictor(builder, scenario, chain.accumulator.GetOutputPort("esec"))
                 if predict else None)
    robots, monitored, model_plants = add_robots(
        builder, cell, scenario, watcher.perception.GetOutputPort("observations"), commands)
    visualizer = add_visualizer(builder, cell, scenario, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"robot_cell_config{config}")
    monitor = GraspMonitor(cell.plant, monitored, cell.object_bodies,
                           tolerance=scenario.grasp_tolerance)
    return RobotCell(diagram, cell.plant, cell.scene_graph, robots, chain, predictor,
                     watcher.perception, monitor, cell.object_bodies, watcher.names, meshcat,
                     visualizer, model_plants)


def start_simulation(diagram, monitor: GraspMonitor, visualizer=None, svg: str | None = None):
    """A Simulator of a robot-cell Diagram with the grasp monitor installed (every weld
    off) and, with a visualizer, recording; ``svg`` draws the Diagram first.
    Returns (simulator, its root context); the caller calls Initialize."""
    from pydrake.systems.analysis import Simulator

    if svg:
        write_diagram_svg(diagram, svg)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    monitor.initialize(root)
    simulator.set_monitor(monitor)
    if visualizer is not None:
        visualizer.StartRecording(set_transforms_while_recording=False)
    return simulator, root


def save_recording(visualizer, meshcat, path: str | None) -> None:
    """Write the Meshcat recording as a self-contained HTML file."""
    if visualizer is None or not path:
        return
    visualizer.StopRecording()
    visualizer.PublishRecording()
    write_text(path, meshcat.StaticHtml())


class TimedRun:
    """A run's real-time factor from its ``sim_time`` and ``wall_time`` (seconds)."""

    @property
    def rtf(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


@dataclass
class ActionRun(TimedRun):
    """The outcome of one robot action (``sequences.robot_action`` writes it as JSON)."""

    action: str
    robot: str
    config: str
    success: bool
    reason: str
    object: str
    object_error_m: float | None
    sim_time: float
    wall_time: float
    esec: object
    prediction: object
    grasp_offsets: list
    status: object


def simulate_action(scenario: RobotCellScenario, config: str, robot: str, action: str,
                    record: str | None = None, svg: str | None = None, settle: float = 0.5,
                    timeout: float = 60.0, progress=None) -> ActionRun:
    """One robot performs one action from configuration ``config``'s initial state while
    the camera pipeline watches its hand; the other robot stays at home."""
    import time

    from esec_drake.robot.commands import DONE, FAILED

    targets = scenario.targets(config, action)
    meshcat = local_meshcat() if record else None
    cell = build_robot_cell(scenario, config, robot, {robot: RobotCommand(1, action, targets)},
                            meshcat)
    simulator, root = start_simulation(cell.diagram, cell.monitor, cell.visualizer, svg)
    source = cell.robots[robot].source
    source_context = source.GetMyContextFromRoot(root)
    start = time.perf_counter()
    simulator.Initialize()
    t, end = 0.0, None
    while cell.monitor.fault is None and t < timeout:
        t = round(t + 0.5, 6) if end is None else end
        simulator.AdvanceTo(t)
        t = root.get_time()
        status = source.GetOutputPort("status").Eval(source_context)
        if progress:
            progress(t, status)
        if end is not None:
            break
        if status.state in (DONE, FAILED):
            end = t + settle
    wall = time.perf_counter() - start
    save_recording(cell.visualizer, meshcat, record)
    status = source.GetOutputPort("status").Eval(source_context)
    plant_context = cell.plant.GetMyContextFromRoot(root)
    error = None
    if status.goal:
        final = cell.plant.EvalBodyPoseInWorld(
            plant_context, cell.object_bodies[targets.object]).translation()
        error = float(np.linalg.norm(final - np.asarray(status.goal)))
    fault = cell.monitor.fault
    if fault is not None:
        reason = fault.message()
    elif status.state != DONE:
        reason = f"{action} did not finish within {timeout:.0f} s (state {status.state})"
    elif error is None or error > 0.01:
        reason = f"{targets.object} ended {error * 100:.1f} cm from its goal"
    else:
        reason = ""
    acc = cell.chain.accumulator
    esec = acc.final_esec(acc.GetMyContextFromRoot(root))
    prediction = None
    if cell.predictor is not None:
        prediction = cell.predictor.GetOutputPort("prediction").Eval(
            cell.predictor.GetMyContextFromRoot(root))
    return ActionRun(action, robot, config, reason == "", reason, targets.object, error,
                     root.get_time(), wall, esec, prediction, cell.monitor.grasp_offsets, status)
