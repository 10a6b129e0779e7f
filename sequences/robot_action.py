"""One robot performs one action in the robot cell, watched by the camera pipeline.

    esec robot-action --action NAME --robot left|right [--config 1|2]
                      [--perception camera|oracle] [--record OUT.html]
                      [--svg OUT.svg] [--json OUT.json]

The whole Diagram runs (plant, camera, perception, relations, accumulator, predictor,
both robots' DMP sources and controllers; diagrams/robot_cell.py). The robot plans its
action from the perceived objects, does it and returns home; the other stays home. The
JSON is ``{"action", "robot", "config", "success", "reason", "object", "object_error_m",
"sim_time", "wall_time", "rtf", "grasp_offsets_m", "esec": <esec/1>, "predicted",
"prediction": {"action", "column", "t", "P"}}``: ``predicted`` is the class the
block-world library (libraries/block_world_esec.json) gives the chain the camera built,
null when none stands out. A failed action (missed grasp, an object that moved without
being held, IK failure, a joint limit) still writes the JSON and the recording, with
``"success": false`` and the reason (also on stderr); the exit status is then 1. An
unknown action, robot or config, a bad scenario file or output path: exit status 2 and
one line naming it, before anything is built (esec_drake.cli.common).
"""
import dataclasses
import sys

from esec_drake.cli.common import (
    EXIT_UNFINISHED,
    BadInput,
    CommandParser,
    Outputs,
    add_perception,
    log,
    quiet,
    run_main,
    wrote,
)
from esec_drake.diagrams.robot_cell import (
    SCENARIO,
    CellBuildError,
    load_scenario,
    simulate_action,
)
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.output_files import write_json
from esec_drake.robot.action_plans import ACTIONS
from esec_drake.scenario_files import ScenarioError


def parser() -> CommandParser:
    p = CommandParser("robot-action", __doc__)
    p.add_argument("--action", required=True, choices=ACTIONS, help="the action to do")
    p.add_argument("--robot", required=True, help="the robot that does it: a robot of the "
                   "scenario (the shipped cell: left or right)")
    p.add_argument("--config", default="1", help="the initial configuration: one of the "
                   "scenario's (the shipped cell: 1 or 2; default 1)")
    add_perception(p)
    p.add_argument("--scenario", default=SCENARIO,
                   help="robot-cell scenario YAML (default the shipped cell)")
    p.add_argument("--json", metavar="OUT.json", help="the result as JSON")
    p.add_argument("--record", metavar="OUT.html", help="the Meshcat recording")
    p.add_argument("--svg", metavar="OUT.svg", help="the Diagram, drawn")
    return p


def run_json(run) -> dict:
    prediction = run.prediction
    entry = {"action": None, "column": None, "t": None, "P": None}
    if prediction is not None and prediction.action is not None:
        t0 = run.esec.columns[0].t if run.esec.columns else 0.0
        tot = run.esec.tot or 0.0
        entry = {"action": prediction.action, "column": prediction.column,
                 "t": round(prediction.t, 3),
                 "P": round((1.0 - (prediction.t - t0) / tot) * 100.0, 2) if tot else None}
    return {"action": run.action, "robot": run.robot, "config": run.config,
            "success": run.success, "reason": run.reason, "object": run.object,
            "object_error_m": None if run.object_error_m is None else round(run.object_error_m, 5),
            "sim_time": round(run.sim_time, 3), "wall_time": round(run.wall_time, 2),
            "rtf": round(run.rtf, 3),
            "grasp_offsets_m": [{"robot": r, "object": o, "t": round(t, 3), "offset": round(d, 5)}
                                for r, o, t, d in run.grasp_offsets],
            "esec": run.esec.to_json(), "predicted": entry["action"], "prediction": entry}


def main(argv=None) -> int:
    return run_main(parser(), act, argv)


def act(args) -> int:
    try:
        scenario = dataclasses.replace(load_scenario(args.scenario), perception=args.perception)
    except ScenarioError as e:
        raise BadInput(str(e)) from None
    try:
        scenario.robot(args.robot)
        scenario.targets(args.config, args.action)
    except ValueError as e:
        raise BadInput(f"{args.scenario}: {e}") from None
    from esec_drake.prediction.library import library_paths
    outputs = Outputs([args.scenario, *(library_paths(scenario.library).values()
                                        if scenario.library else ())])
    for option in ("json", "record", "svg"):   # before the run, not after
        outputs.add(getattr(args, option), f"--{option}")

    def progress(t, status):
        if quiet():
            return
        bar = int(20 * min(1.0, (t - status.start) / max(status.end - status.start, 1e-9))) \
            if status.end > status.start else 0
        print(f"\r  t={t:5.1f} s  [{'#' * bar}{'.' * (20 - bar)}]  {status.state:8}",
              end="", file=sys.stderr, flush=True)

    try:
        run = simulate_action(scenario, args.config, args.robot, args.action,
                              record=args.record, svg=args.svg, progress=progress)
    except CellBuildError as e:   # raised as the Diagram is built, before it runs
        raise BadInput(f"{args.scenario}: the robot cell cannot be built: {e}") from None
    if not quiet():
        print(file=sys.stderr)
    result = run_json(run)
    print(format_esec(run.esec))
    print(f"{args.action} by the {args.robot} robot, config {args.config}, {args.perception} "
          f"perception: {'success' if run.success else 'FAILED: ' + run.reason}")
    if run.object_error_m is not None:
        print(f"  {run.object} ended {run.object_error_m * 1000:.1f} mm from its goal")
    print(f"  predicted: {result['predicted'] or 'unknown'}"
          + (f" at C{result['prediction']['column']} (P {result['prediction']['P']})"
             if result["predicted"] else ""))
    print(f"  {run.sim_time:.1f} s simulated in {run.wall_time:.1f} s (real-time factor {run.rtf:.2f})")
    if args.json:
        write_json(args.json, result)
        wrote(args.json, "the run as JSON")
    if args.record:
        wrote(args.record, "Meshcat recording of the run (open it in a browser)")
    if args.svg:
        wrote(args.svg, "the Diagram")
    if not run.success:
        log.error("%s by the %s robot: unfinished: %s", args.action, args.robot, run.reason)
        return EXIT_UNFINISHED
    return 0


if __name__ == "__main__":
    sys.exit(main())
