"""The robots' game (the paper's robot experiment, Table 2) as one Drake Diagram.

    robot cell (plant, both arms and hands, camera; diagrams/robot_cell.py)
    camera -> ObjectPerception (both hands, the table, the objects)   per step k:
           -> ObservationGate(k): the acting robot's hand as H -> Relations
              -> EsecAccumulator -> Predictor
    Sequencer <- every step's prediction, both robots' status
    Sequencer -> both robots' commands, every step's camera window

Agents alternate through the sequence; the observer of step k (the other robot) watches
the acting hand through the camera pipeline and starts step k+1 when its Predictor has
recognised step k (ESEC or SEC mode) or when step k has ended ("none"), never before its
own previous action has ended (systems.sequencer, the timing rule of
systems.chain_timing). Step k's Predictor holds the block-world library: by default all
its classes, as the paper's prediction moments (Table 1) were found among the ten VR
actions; ``predict_among: remaining`` restricts it to the actions not yet done (the
library's calibrated thresholds are kept), an observer that knows the game's five
actions. The simulator steps everything; the GraspMonitor ends a run on a fault. A
scenario is a typed YAML file (sequences/sequence1.yaml ...).
"""
import dataclasses
import os
import time
from dataclasses import dataclass, field

from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder

from esec_drake.diagrams.block_world import local_meshcat
from esec_drake.diagrams.esec_pipeline import add_esec_chain
from esec_drake.diagrams.robot_cell import (
    TimedRun,
    add_cell_plant,
    add_predictor,
    add_robots,
    add_visualizer,
    add_watcher,
    load_scenario,
    raises_cell_build_error,
    save_recording,
    start_simulation,
)
from esec_drake.game.observation_gate import ObservationGate
from esec_drake.game.sequencer import Sequencer
from esec_drake.game.sequencer_core import MODES, SequenceStep
from esec_drake.robot.action_plans import ACTIONS as ROBOT_ACTIONS
from esec_drake.robot.grasp_monitor import GraspMonitor
from esec_drake.scenario_files import ScenarioError, load_typed

PREDICT_AMONG = ("library", "remaining")


@dataclass
class SequenceScenario:
    """One sequence of Table 2: its number, the initial configuration (Figure 8), the
    five actions in order, the agents in turn (the first acts first), the robot-cell
    scenario it runs in, the classes the observer predicts among ("library": all of the
    library's; "remaining": the actions of the sequence not yet done), when the first
    action starts and how long a run may take."""

    sequence: int = 1
    config: str = "1"
    actions: list[str] = field(default_factory=list)
    agents: list[str] = field(default_factory=lambda: ["left", "right"])
    cell: str = "scenes/robot_cell.yaml"
    mode: str = "esec"
    predict_among: str = "library"
    start_time: float = 0.5
    timeout: float = 300.0


def load_sequence(path: str, **overrides) -> SequenceScenario:
    """The sequence file ``path`` with ``overrides``, checked before anything is built:
    any mistake is a ScenarioError naming the file (the sequence or its cell file) and
    the field."""
    scenario = load_typed(SequenceScenario, path)
    scenario = dataclasses.replace(scenario, **overrides)
    # the cell file is named relative to the sequence file's folder
    scenario = dataclasses.replace(
        scenario, cell=os.path.join(os.path.dirname(os.path.abspath(path)), scenario.cell))
    check_sequence(path, scenario)
    return scenario


def check_sequence(path: str, scenario: SequenceScenario) -> None:
    """Everything a game needs of its scenario and cell file: modes, names that exist
    (actions, robots, the configuration and its objects for each action), times."""
    def bad(field, problem):
        raise ScenarioError(path, field, problem)

    if scenario.mode not in MODES:
        bad("mode", f"unknown mode {scenario.mode!r}; valid: {', '.join(MODES)}")
    if scenario.predict_among not in PREDICT_AMONG:
        bad("predict_among", f"unknown {scenario.predict_among!r}; valid: "
            f"{', '.join(PREDICT_AMONG)}")
    if not scenario.actions:
        bad("actions", "no actions")
    for k, action in enumerate(scenario.actions):
        if action not in ROBOT_ACTIONS:
            bad(f"actions[{k}]", f"unknown action {action!r}; the robots do "
                f"{', '.join(ROBOT_ACTIONS)}")
    if not scenario.start_time >= 0:
        bad("start_time", f"must be >= 0 s, got {scenario.start_time}")
    if not scenario.timeout > 0:
        bad("timeout", f"must be > 0 s, got {scenario.timeout}")
    if not scenario.start_time < scenario.timeout:
        bad("start_time", f"{scenario.start_time} s is not before the timeout "
            f"({scenario.timeout} s): the game would never start")
    if len(scenario.agents) != 2 or len(set(scenario.agents)) != 2:
        bad("agents", f"must be two different robots, got {scenario.agents}")
    if not os.path.isfile(scenario.cell):
        bad("cell", f"{scenario.cell}: no such file")
    cell = load_scenario(scenario.cell)
    for k, agent in enumerate(scenario.agents):
        if agent not in cell.robots:
            bad(f"agents[{k}]", f"unknown robot {agent!r}; {scenario.cell} has "
                f"{', '.join(cell.robots)}")
    if scenario.config not in cell.configurations:
        bad("config", f"unknown configuration {scenario.config!r}; {scenario.cell} has "
            f"{', '.join(cell.configurations)}")
    for k, action in enumerate(scenario.actions):
        try:
            cell.targets(scenario.config, action)
        except ValueError as e:
            bad(f"actions[{k}]", f"{e} (in {scenario.cell})")


@dataclass
class RobotGame:
    diagram: object
    cell: object
    robots: dict
    sequencer: Sequencer
    chains: list
    predictors: list
    monitor: GraspMonitor
    meshcat: object
    visualizer: object
    robot_models: list


@raises_cell_build_error
def build_robot_game(sequence: SequenceScenario, meshcat: Meshcat | None = None,
                     perception: str | None = None) -> RobotGame:
    """The game's Diagram; ``perception`` ("camera" or "oracle") overrides the cell
    file's."""
    overrides = {} if perception is None else {"perception": perception}
    scenario = load_scenario(sequence.cell, **overrides)
    steps = [SequenceStep(action, sequence.agents[k % 2], scenario.targets(sequence.config, action))
             for k, action in enumerate(sequence.actions)]
    for agent in sequence.agents:
        scenario.robot(agent)
    builder = DiagramBuilder()
    cell = add_cell_plant(builder, scenario, sequence.config)
    # one perception with both hands as rows of their own; each step's gate picks its
    # acting robot's hand as H
    watcher = add_watcher(builder, cell, scenario, tuple(sequence.agents))
    sequencer = builder.AddNamedSystem("sequencer", Sequencer(
        steps, sequence.mode, tuple(sequence.agents), start_time=sequence.start_time,
        update_rate=scenario.camera.fps))
    chains, predictors = [], []
    library_mode = "sec" if sequence.mode == "sec" else "esec"
    for k, step in enumerate(steps):
        rows, names, kinds = watcher.chain_view(step.agent)
        gate = builder.AddNamedSystem(f"step{k}_gate", ObservationGate(k, rows, names))
        builder.Connect(watcher.perception.GetOutputPort("observations"), gate.GetInputPort("observations"))
        builder.Connect(sequencer.GetOutputPort("windows"), gate.GetInputPort("windows"))
        chain = add_esec_chain(builder, gate.GetOutputPort("observations"), names,
                               kinds, watcher.view, scenario.relations,
                               scenario.camera.fps, prefix=f"step{k}_")
        classes = sequence.actions[k:] if sequence.predict_among == "remaining" else None
        predictor = add_predictor(builder, scenario, chain.accumulator.GetOutputPort("esec"),
                                  library_mode, name=f"step{k}_predictor", classes=classes)
        builder.Connect(predictor.GetOutputPort("prediction"), sequencer.GetInputPort(f"prediction_{k}"))
        chains.append(chain)
        predictors.append(predictor)
    observations = watcher.perception.GetOutputPort("observations")
    robots, monitored, models = add_robots(
        builder, cell, scenario, observations,
        {agent: sequencer.GetOutputPort(f"{agent}_command") for agent in sequence.agents})
    for agent in sequence.agents:
        builder.Connect(robots[agent].source.GetOutputPort("status"),
                        sequencer.GetInputPort(f"{agent}_status"))
    visualizer = add_visualizer(builder, cell, scenario, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"robot_game_sequence{sequence.sequence}_{sequence.mode}")
    monitor = GraspMonitor(cell.plant, monitored, cell.object_bodies,
                           tolerance=scenario.grasp_tolerance)
    return RobotGame(diagram, cell, robots, sequencer, chains, predictors, monitor, meshcat,
                     visualizer, models)


@dataclass
class GameRun(TimedRun):
    sequence: SequenceScenario
    report: object
    fault: object
    sim_time: float
    wall_time: float
    esecs: list


def simulate_game(sequence: SequenceScenario, record: str | None = None,
                  svg: str | None = None, progress=None,
                  perception: str | None = None) -> GameRun:
    """Run the sequence until its last action ends, a fault ends it, or the timeout."""
    meshcat = local_meshcat() if record else None
    game = build_robot_game(sequence, meshcat, perception)
    simulator, root = start_simulation(game.diagram, game.monitor, game.visualizer, svg)
    sequencer_context = game.sequencer.GetMyContextFromRoot(root)
    start = time.perf_counter()
    simulator.Initialize()
    t = 0.0
    while t < sequence.timeout and game.monitor.fault is None:
        t = min(sequence.timeout, t + 1.0)
        simulator.AdvanceTo(t)
        t = root.get_time()
        report = game.sequencer.GetOutputPort("report").Eval(sequencer_context)
        if progress:
            progress(t, report)
        if report.finished or report.failure is not None:
            simulator.AdvanceTo(t + 0.5)
            break
    wall = time.perf_counter() - start
    save_recording(game.visualizer, meshcat, record)
    report = game.sequencer.GetOutputPort("report").Eval(sequencer_context)
    esecs = [c.accumulator.final_esec(c.accumulator.GetMyContextFromRoot(root))
             for c in game.chains]
    return GameRun(sequence, report, game.monitor.fault, root.get_time(), wall, esecs)
