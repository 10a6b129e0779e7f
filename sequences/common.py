"""What every ``esec`` subcommand shares: its parser, its one error line and exit
statuses, the checks of the paths it writes, and its log.

Exit statuses, the same in every command:

* 0: done.
* 1: a run that started and ended unfinished (a timeout, a failed action, a failed
  simulation); it says why on stderr and, where it writes one, in its JSON.
* 2: bad input (an option, a scenario, an input file, an output path that cannot be
  written or that names an input): one line on stderr, ``PROG: error: ...``, naming the
  file or the option and what is wrong; nothing has been written and no input touched.
  Every command checks all it can know before it starts any work.
* 130: interrupted (Ctrl-C); outputs are written whole or not at all.

The log (``-q`` / ``-v``, through ``logging``) is stderr: progress, a line for every
file written (``wrote PATH: what it is``), and with ``-v`` Drake's own messages (such
as Meshcat's "listening" URL). Results (tables, predictions) go to stdout.
"""
from __future__ import annotations

import argparse
import logging
import math
import os
import sys

from esec_drake.cli.main import prog, version
from esec_drake.output_files import OutputError, check_output_path
from esec_drake.study.progress import quiet  # noqa: F401  (-q, for the commands' progress)

EXIT_DONE, EXIT_UNFINISHED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
# --perception: what watches the scene, the same name and default in every command
PERCEPTIONS = ("camera", "oracle")
PERCEPTION_HELP = ("camera: the depth camera and point-cloud segmentation (default); "
                   "oracle: the exact boxes of the simulation")

log = logging.getLogger("esec")


class BadInput(Exception):
    """Bad input, found before any work: one line naming the file or option, exit 2."""


class CommandParser(argparse.ArgumentParser):
    """The parser of subcommand ``name``: ``--version``, ``-q`` / ``-v``, help from the
    module docstring's first paragraph, and a usage error as ``BadInput`` (one line)
    rather than argparse's usage block."""

    def __init__(self, name: str, doc: str, **kwargs):
        super().__init__(prog=prog(name), description=doc.split("\n\n")[0], **kwargs)
        self.add_argument("--version", action="version", version=f"esec {version()}",
                          help="print the version and exit")
        add_verbosity(self)

    def error(self, message):
        raise BadInput(message)


def add_verbosity(parser: argparse.ArgumentParser, default=0,
                  verbose_help: str = "also Drake's messages (e.g. Meshcat's URL) and debug "
                  "lines") -> None:
    """``-q`` / ``-v`` into ``args.verbosity`` (-1, 0, 1). A subcommand's own parser
    passes ``default=argparse.SUPPRESS``, so that it keeps what its parent was given."""
    loud = parser.add_mutually_exclusive_group()
    loud.add_argument("-q", "--quiet", dest="verbosity", action="store_const", const=-1,
                      default=default, help="no progress and no 'wrote' lines: results and "
                      "errors only")
    loud.add_argument("-v", "--verbose", dest="verbosity", action="store_const", const=1,
                      default=default, help=verbose_help)


def add_perception(parser: argparse.ArgumentParser, default: str = "camera") -> None:
    parser.add_argument("--perception", choices=PERCEPTIONS, default=default,
                        help=PERCEPTION_HELP.replace(" (default)", "") + f" (default {default})")


def configure_logging(verbosity: int = 0) -> None:
    """stderr, messages only: INFO (progress, wrote lines), WARNING with -q, DEBUG and
    Drake's INFO with -v."""
    level = {-1: logging.WARNING, 0: logging.INFO}.get(verbosity, logging.DEBUG)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    log.handlers[:] = [handler]
    log.setLevel(level)
    log.propagate = False
    # pydrake sets its logger's level when it is imported (later, lazily): a filter stays
    drake = logging.getLogger("drake")
    for old in [f for f in drake.filters if isinstance(f, _DrakeMessages)]:
        drake.removeFilter(old)
    drake.addFilter(_DrakeMessages(logging.DEBUG if verbosity > 0 else logging.WARNING))


class _DrakeMessages(logging.Filter):
    """Drake's own log records at ``level`` or above (Meshcat's URL is INFO)."""

    def __init__(self, level: int):
        super().__init__()
        self.level = level

    def filter(self, record) -> bool:
        return record.levelno >= self.level


def wrote(path: str, what: str) -> None:
    log.info("wrote %s: %s", path, what)


def _same_file(a: str, b: str) -> bool:
    if os.path.abspath(a) == os.path.abspath(b):
        return True
    try:   # a hard link, or another spelling of the same path (not a symlink: renaming
        # over a symlink replaces the link and leaves its target alone)
        return not os.path.islink(a) and os.path.samefile(a, b)
    except OSError:
        return False


class Outputs:
    """The paths a command will write, each checked before the work: writable, not a
    directory, not one of the command's ``inputs`` and not given twice."""

    def __init__(self, inputs=()):
        self.inputs = [p for p in inputs if p]
        self.paths: list[str] = []

    def add(self, path: str | None, option: str) -> str | None:
        if path is None:
            return None
        try:
            check_output_path(path)
        except OutputError as e:
            raise BadInput(f"{option}: {e}") from None
        for other in self.inputs:
            if _same_file(path, other):
                raise BadInput(f"{option}: {path} is an input of this command; it would be "
                               "overwritten (give another path)")
        for other in self.paths:
            if _same_file(path, other):
                raise BadInput(f"{option}: {path} is written by another option too")
        self.paths.append(path)
        return path


def check_input_file(path: str, what: str) -> str:
    """``path`` if it is a readable regular file; BadInput naming it otherwise."""
    if not os.path.exists(path):
        raise BadInput(f"{path}: no such file ({what})")
    if os.path.isdir(path):
        raise BadInput(f"{path}: is a directory, not {what}")
    if not os.path.isfile(path):   # a FIFO would block, a device never end
        raise BadInput(f"{path}: is not a regular file ({what})")
    if not os.access(path, os.R_OK):
        raise BadInput(f"{path}: cannot be read ({what})")
    return path


def study_results(folder: str) -> tuple[str, dict]:
    """(path, data) of a study's ``folder/results.json``: a JSON object with a list of
    ``trials``; BadInput naming the file otherwise (the trials themselves are the
    caller's to check)."""
    import json
    path = os.path.join(folder, "results.json")
    if os.path.exists(path):
        check_input_file(path, "a study's results file")
    try:
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        raise BadInput(f"{path}: no such file (run esec study --out {folder})") from None
    except IsADirectoryError:
        raise BadInput(f"{path}: is a directory, not a study's results file") from None
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as e:
        raise BadInput(f"{path}: not a study results file (not JSON: "
                       f"{'nested too deeply' if isinstance(e, RecursionError) else e})") from None
    trials = data.get("trials") if isinstance(data, dict) else None
    if not isinstance(trials, list):
        raise BadInput(f"{path}: trials: expected a list of trials (a results.json of "
                       f"esec study), got {type(trials).__name__}")
    return path, data


def in_range(value, option: str, low=None, high=None, integer: bool = False):
    """``value`` if it is a finite number within [low, high]; BadInput naming the option
    otherwise (NaN, infinities and booleans are not numbers here)."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value) and (not integer or float(value).is_integer())
    if ok and low is not None:
        ok = value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        bounds = ("" if low is None and high is None else f" >= {low}" if high is None
                  else f" <= {high}" if low is None else f" in {low}..{high}")
        raise BadInput(f"{option}: need a{'n integer' if integer else ' finite number'}"
                       f"{bounds}, got {value!r}")
    return value


def out_folder(path: str, option: str = "--out") -> str:
    """A folder option that must name one (the commands write several files in it)."""
    if not isinstance(path, str) or not path.strip():
        raise BadInput(f"{option}: an output folder must not be empty")
    return path


def sequence_inputs(path: str, scenario) -> list[str]:
    """The files a game reads: the sequence, its cell file and the cell's library."""
    from esec_drake.diagrams.robot_cell import load_scenario
    from esec_drake.prediction.library import library_paths
    cell = load_scenario(scenario.cell)
    libraries = list(library_paths(cell.library).values()) if cell.library else []
    return [path, scenario.cell, *libraries]


def sequence_arg(name: str, **overrides):
    """The sequence file a command was given (a path, or a shipped one's name) and its
    checked scenario: ``(path, SequenceScenario)``; BadInput naming file and field."""
    from esec_drake.diagrams.robot_game import load_sequence
    from esec_drake.resources import sequence_file
    from esec_drake.scenario_files import ScenarioError
    path = sequence_file(name)
    if not os.path.exists(path):
        raise BadInput(f"{name}: no such sequence file (the shipped ones: sequence1, "
                       "sequence2, sequence3)")
    check_input_file(path, "a sequence file")
    try:
        return path, load_sequence(path, **overrides)
    except ScenarioError as e:
        raise BadInput(str(e)) from None


def run_main(parser: CommandParser, body, argv=None) -> int:
    """Parse ``argv`` and run ``body(args)`` (its return value is the exit status, None
    for 0): bad input is one line and exit 2, Ctrl-C exit 130."""
    try:
        args = parser.parse_args(sys.argv[1:] if argv is None else argv)
        configure_logging(args.verbosity)
        status = body(args)
    except BadInput as e:   # one line, whatever the names in it hold
        message = str(e).replace("\r", "\\r").replace("\n", "\\n")
        print(f"{parser.prog}: error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:   # the reader of stdout went away (| head): not our error
        try:   # (and Python's flush of stdout at exit must not report it either)
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return EXIT_DONE
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_DONE if status is None else status
