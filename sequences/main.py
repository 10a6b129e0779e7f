"""``esec``: the project's one command; each subcommand is a module of this package.

    esec SUBCOMMAND [ARGS...]      (or python -m sequences SUBCOMMAND in a checkout,
                                    python -m esec_drake.cli SUBCOMMAND when installed)
    esec SUBCOMMAND --help
    esec --help | --version

A subcommand's module is imported only when it runs, so ``esec --help`` starts fast
(no Drake import). ``python -m sequences.NAME`` runs the same module directly in a
checkout. A module names itself in its usage with ``prog(NAME)``: ``esec NAME`` when
run through this dispatcher, ``python -m sequences.NAME`` otherwise.
"""
from __future__ import annotations

import importlib
import sys

# name on the command line -> (module of this package, one line for ``esec --help``)
SUBCOMMANDS = {
    "encode": ("encode", "tracks or a simulated scene as an ESEC, and the predicted action"),
    "study": ("study", "the block-world study: accuracy and P; build the libraries"),
    "figure5": ("figure5", "a study's recognition columns and dendrogram (Figure 5)"),
    "chain": ("chain", "two agents chain actions on predictions (Figure 4, Table 2)"),
    "robot-action": ("robot_action", "one robot does one action, watched by the camera"),
    "run": ("run", "two robots play a sequence, each predicting the other"),
    "demo": ("demo", "the camera Hide against Figure 1, then sequence 1 in 3 modes"),
    "bench": ("bench", "frame rates and real-time factors of the pipeline"),
    "human-study": ("human_study", "the paper's human experiment in a browser; its figures"),
}

_DIRECT = "python -m sequences."   # the usage a module shows when run on its own
_via: str | None = None            # "esec" (or "python -m sequences") while dispatching


def prog(name: str) -> str:
    """The ``prog`` of subcommand ``name``'s ArgumentParser: ``esec name`` when run
    through ``esec``, ``python -m sequences.<module>`` when the module runs directly."""
    if _via is not None:
        return f"{_via} {name}"
    module = SUBCOMMANDS.get(name, (name.replace("-", "_"),))[0]
    return _DIRECT + module


def version() -> str:
    from esec_drake import __version__
    return __version__


def usage(command: str = "esec") -> str:
    width = max(map(len, SUBCOMMANDS))
    lines = [f"usage: {command} SUBCOMMAND [ARGS...]",
             f"       {command} SUBCOMMAND --help",
             f"       {command} --help | --version",
             "",
             "Enriched Semantic Event Chains for action prediction, in a Drake closed loop.",
             "",
             "subcommands:"]
    lines += [f"  {name:{width}}  {summary}" for name, (_, summary) in SUBCOMMANDS.items()]
    return "\n".join(lines)


def main(argv=None, command: str = "esec") -> int:
    """Run ``command SUBCOMMAND ARGS...``; returns the subcommand's exit status (2 for an
    unknown subcommand, with one line naming the valid ones)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        print(usage(command), file=sys.stderr)
        return 2
    first, rest = argv[0], argv[1:]
    if first in ("-h", "--help", "help") and not rest:
        print(usage(command))
        return 0
    if first == "help" and rest:           # esec help NAME == esec NAME --help
        first, rest = rest[0], ["--help"]
    if first in ("-V", "--version"):
        print(f"esec {version()}")
        return 0
    if first not in SUBCOMMANDS:
        print(f"{command}: unknown subcommand {first!r}; valid: {', '.join(SUBCOMMANDS)}",
              file=sys.stderr)
        return 2
    # Always this package's installed name: the modules read ``_via`` from
    # esec_drake.cli.main, whatever name (sequences.main) this file was run under.
    module = importlib.import_module(f"esec_drake.cli.{SUBCOMMANDS[first][0]}")
    dispatcher = importlib.import_module("esec_drake.cli.main")
    previous, dispatcher._via = dispatcher._via, command
    try:
        status = module.main(rest)
    finally:
        dispatcher._via = previous
    return 0 if status is None else status


if __name__ == "__main__":
    from esec_drake.cli.main import main as esec_main
    sys.exit(esec_main(command="python -m sequences.main"))
