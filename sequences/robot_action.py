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
``"success": false`` and the reason; the exit status is then 1. An unknown action,
robot or config: exit status 2 and one line listing the valid names.
"""
import argparse
import dataclasses
import sys

from esec_drake.cli.main import prog as command_prog
from esec_drake.diagrams.robot_cell import SCENARIO, load_scenario, simulate_action
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.output_files import OutputError, check_output_path, write_json
from esec_drake.robot.action_plans import ACTIONS

EXIT_BAD_INPUT, EXIT_FAILED = 2, 1


def parse_args(argv):
    p = argparse.ArgumentParser(prog=command_prog("robot-action"),
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--action", required=True, help=f"one of {', '.join(ACTIONS)}")
    p.add_argument("--robot", required=True, help="left or right")
    p.add_argument("--config", default="1", help="initial configuration: 1 or 2")
    p.add_argument("--perception", default=None, help="camera (default) or oracle")
    p.add_argument("--scenario", default=SCENARIO, help="robot-cell scenario YAML")
    p.add_argument("--record", metavar="OUT.html", help="Meshcat recording")
    p.add_argument("--svg", metavar="OUT.svg", help="the Diagram, drawn")
    p.add_argument("--json", metavar="OUT.json", help="the result as JSON")
    return p.parse_args(argv)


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
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        scenario = load_scenario(args.scenario)
        if args.perception is not None:
            if args.perception not in ("camera", "oracle"):
                raise ValueError(f"unknown perception {args.perception!r}; valid: camera, oracle")
            scenario = dataclasses.replace(scenario, perception=args.perception)
        scenario.robot(args.robot)
        scenario.targets(args.config, args.action)
        for path in (args.json, args.record, args.svg):   # before the run, not after
            if path:
                check_output_path(path)
    except (ValueError, OSError, RuntimeError, OutputError) as error:
        print(f"robot_action: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT

    def progress(t, status):
        bar = int(20 * min(1.0, (t - status.start) / max(status.end - status.start, 1e-9))) \
            if status.end > status.start else 0
        print(f"\r  t={t:5.1f} s  [{'#' * bar}{'.' * (20 - bar)}]  {status.state:8}",
              end="", file=sys.stderr, flush=True)

    run = simulate_action(scenario, args.config, args.robot, args.action, record=args.record,
                          svg=args.svg, progress=progress)
    print(file=sys.stderr)
    result = run_json(run)
    print(format_esec(run.esec))
    print(f"{args.action} by the {args.robot} robot, config {args.config}: "
          f"{'success' if run.success else 'FAILED: ' + run.reason}")
    if run.object_error_m is not None:
        print(f"  {run.object} ended {run.object_error_m * 1000:.1f} mm from its goal")
    print(f"  predicted: {result['predicted'] or 'unknown'}"
          + (f" at C{result['prediction']['column']} (P {result['prediction']['P']})"
             if result["predicted"] else ""))
    print(f"  {run.sim_time:.1f} s simulated in {run.wall_time:.1f} s (real-time factor {run.rtf:.2f})")
    if args.json:
        write_json(args.json, result)
        print(f"  wrote {args.json}")
    if args.record:
        print(f"  recording: {args.record}")
    return 0 if run.success else EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
