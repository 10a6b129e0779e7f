"""The paper's human experiment in a browser: serve it, simulate participants, analyse.

    esec human-study serve --db FILE.sqlite [--host 127.0.0.1] [--port 8000]
                           [--trials N] [--variants V] [--seed S] [--stimuli DIR]
    esec human-study simulate --url URL --admin-token TOKEN [--participants N]
                           [--browsers B] [--trials K] [--delay S] [--accuracy A] [--seed S]
    esec human-study analyze FILE.sqlite [--out DIR] [--action NAME]

serve: participants open the printed address in a browser: consent, ten training
trials (one per action, the action highlighted), then N trials of the block world's
evaluation variants (all 300 by default) in an order of their own; they press the space
bar (or tap) when they know the action and then pick it from the ten. Every answer is in
FILE before the next trial is served; a reload, a closed tab or a restart of the server
continues where each participant was. The stimuli (the objects' poses at 30 fps, and the
ESEC of each variant) are made once into --stimuli. The server binds 127.0.0.1 unless
--host says otherwise; the admin token it prints guards the export and the ESEC timing.
It is $ESEC_ADMIN_TOKEN when that is set (at least 16 characters), so that a restart
keeps it; else a new random one each start.

simulate: scripted participants take the experiment through the server: B of them in
headless Chromium (Debian's chromium, driven by Playwright), the others through its
JSON API; each presses at the ESEC's prediction moment plus a delay of their own
(lognormal around --delay; 0: exactly at it) and answers right with probability
--accuracy.

analyze: FILE's counted trials as DIR/human_study.json (participant, action, variant,
press time, chosen, correct, P, the ESEC column at the press and its offset from the
ESEC's prediction column) and the paper's human figures 2A, 2B, 2C, 3A and 3B as PNGs.
"""
from __future__ import annotations

import argparse
import os
import socket
import threading

from esec_drake.cli.common import (
    EXIT_UNFINISHED,
    BadInput,
    CommandParser,
    Outputs,
    add_verbosity,
    check_input_file,
    in_range,
    log,
    out_folder,
    run_main,
    wrote,
)

DEFAULT_STIMULI = "out/human_study/stimuli"
MAX_PARTICIPANTS = 200


class _SubParser(argparse.ArgumentParser):
    def error(self, message):
        raise BadInput(message)


def parser() -> CommandParser:
    p = CommandParser("human-study", __doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.description = __doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n")[1]
    subs = p.add_subparsers(dest="what", required=True, parser_class=_SubParser,
                            metavar="serve|simulate|analyze", help="what to do (each has "
                            "its own --help)")
    serve = subs.add_parser("serve", help="run the experiment's web server",
                            description=__doc__.split("\n\n")[2])
    serve.add_argument("--db", required=True, metavar="FILE.sqlite",
                       help="the experiment file: made if new, continued if it exists")
    serve.add_argument("--host", default="127.0.0.1", help="the address to listen on "
                       "(default 127.0.0.1, this machine only; 0.0.0.0 opens it to the lab)")
    serve.add_argument("--port", type=int, default=8000, help="0..65535 (default 8000; 0: any "
                       "free port, printed)")
    serve.add_argument("--trials", type=int, default=None, help="counted trials per "
                       "participant, 1..the pool (default: the whole pool, 10 x --variants)")
    serve.add_argument("--variants", type=int, default=None, help="evaluation variants per "
                       "action in the pool, 1..30 (default 30: the study's 300 actions)")
    serve.add_argument("--seed", type=int, default=None, help="seed of the participants' "
                       "orders, >= 0 (default 0). --trials, --variants and --seed are kept "
                       "in FILE; a restart may leave them out")
    serve.add_argument("--stimuli", default=DEFAULT_STIMULI, metavar="DIR",
                       help=f"where the stimuli are made and kept (default {DEFAULT_STIMULI})")
    serve.add_argument("--jobs", type=int, default=2, help="simulation processes for making "
                       "the stimuli' ESECs, 1..64 (default 2)")

    sim = subs.add_parser("simulate", help="scripted participants through a running server",
                          description=__doc__.split("\n\n")[3])
    sim.add_argument("--url", required=True, help="the server's address, as serve printed it")
    sim.add_argument("--admin-token", default=os.environ.get("ESEC_ADMIN_TOKEN"),
                     help="the admin token serve printed (default: $ESEC_ADMIN_TOKEN, which "
                     "keeps it out of the process list)")
    sim.add_argument("--participants", type=int, default=3,
                     help=f"how many, 1..{MAX_PARTICIPANTS} (default 3)")
    sim.add_argument("--browsers", type=int, default=1, help="how many of them use the real "
                     "page in headless Chromium, 0..4 (default 1); the others the JSON API")
    sim.add_argument("--trials", type=int, default=None, help="counted trials each takes "
                     "before stopping, >= 1 (default: all of their plan)")
    sim.add_argument("--delay", type=float, default=0.3, help="median press delay after the "
                     "ESEC's moment, s, 0..5 (default 0.3; 0: exactly at it)")
    sim.add_argument("--accuracy", type=float, default=0.95, help="chance of the right "
                     "answer, 0..1 (default 0.95)")
    sim.add_argument("--seed", type=int, default=0, help="seed of the participants' "
                     "behaviour, >= 0 (default 0)")

    an = subs.add_parser("analyze", help="the human figures from an experiment file",
                         description=__doc__.split("\n\n")[4])
    an.add_argument("db", metavar="FILE.sqlite", help="the experiment file")
    an.add_argument("--out", default="out/human_study", metavar="DIR",
                    help="the folder of human_study.json and the figures (default out/human_study)")
    an.add_argument("--action", default=None, help="Figure 2A's action (default: the one with "
                    "the most correct presses)")
    for sub in (serve, sim, an):   # -q / -v after the subcommand too
        add_verbosity(sub, argparse.SUPPRESS, "also each request (serve)")
    return p


def main(argv=None) -> int:
    return run_main(parser(), human_study, argv)


def human_study(args):
    return {"serve": serve, "simulate": simulate, "analyze": analyze}[args.what](args)


# ----------------------------------------------------------------------------- serve

def _listen(host: str, port: int) -> socket.socket:
    in_range(port, "--port", 0, 65535, integer=True)
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as e:
        raise BadInput(f"--host: {host!r} is not an address of this machine ({e})") from None
    family, _, _, _, address = infos[0]
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
    except OSError as e:
        sock.close()
        raise BadInput(f"--host/--port: cannot listen on {host}:{port} ({e.strerror or e})") from None
    sock.listen(128)
    return sock


def serve(args):
    from esec_drake.human_study.experiment import ConfigError, Experiment
    from esec_drake.human_study.store import StoreError
    if args.trials is not None:
        in_range(args.trials, "--trials", 1, 300, integer=True)
    if args.variants is not None:
        in_range(args.variants, "--variants", 1, 30, integer=True)
    if args.seed is not None:
        in_range(args.seed, "--seed", 0, None, integer=True)
    in_range(args.jobs, "--jobs", 1, 64, integer=True)
    token = os.environ.get("ESEC_ADMIN_TOKEN") or None
    if token is not None and (len(token) < 16 or not token.isprintable() or " " in token):
        raise BadInput("ESEC_ADMIN_TOKEN: need at least 16 printable characters without "
                       "spaces (or unset it for a random token)")
    if os.path.exists(args.db):
        check_input_file(args.db, "an experiment file")
    else:
        Outputs().add(args.db, "--db")
    out_folder(args.stimuli, "--stimuli")
    sock = _listen(args.host, args.port)   # a port in use fails before the stimuli are made
    try:
        try:
            experiment = Experiment(args.db, args.stimuli, args.trials, args.variants,
                                    args.seed, args.jobs)
        except (StoreError, ConfigError) as e:
            raise BadInput(str(e)) from None
        return _run_server(experiment, sock, args, token)
    finally:
        sock.close()


def _run_server(experiment, sock, args, admin_token: str | None):
    import uvicorn

    from esec_drake.human_study.web_app import create_app
    app = create_app(experiment, admin_token)
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    config = experiment.config
    print(f"serving the human experiment at http://{shown}:{port}/  ({config['trials']} "
          f"trials of {config['variants'] * len(experiment.actions)} per participant, "
          f"{len(experiment.store.participants())} participants so far, answers in {args.db})",
          flush=True)
    print(f"admin token: {app.state.admin_token}", flush=True)
    verbose = getattr(args, "verbosity", 0) > 0
    server = uvicorn.Server(uvicorn.Config(app, log_level="info" if verbose else "warning",
                                           access_log=verbose, lifespan="off"))
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:   # uvicorn shut down cleanly and passes Ctrl-C on: done
        pass
    log.info("stopped; every answer is in %s", args.db)


# ----------------------------------------------------------------------------- simulate

def simulate(args):
    import numpy as np

    from esec_drake.human_study.participants import (
        Behaviour,
        BrowserParticipant,
        HttpParticipant,
        SimulationError,
        admin_get,
    )
    in_range(args.participants, "--participants", 1, MAX_PARTICIPANTS, integer=True)
    in_range(args.browsers, "--browsers", 0, min(4, args.participants), integer=True)
    if args.trials is not None:
        in_range(args.trials, "--trials", 1, None, integer=True)
    in_range(args.delay, "--delay", 0, 5)
    in_range(args.accuracy, "--accuracy", 0, 1)
    in_range(args.seed, "--seed", 0, None, integer=True)
    if not args.url.startswith(("http://", "https://")):
        raise BadInput(f"--url: need http://HOST:PORT/, got {args.url!r}")
    if not args.admin_token:
        raise BadInput("--admin-token: give the token serve printed (or set ESEC_ADMIN_TOKEN)")
    try:   # the server is there and the token is right, before anyone joins
        admin_get(args.url, "/api/admin/status", args.admin_token)
    except SimulationError as e:
        raise BadInput(str(e)) from None
    people = []
    for i in range(args.participants):
        behaviour = Behaviour.draw(np.random.default_rng([args.seed, i]), args.delay, args.accuracy)
        kind = BrowserParticipant if i < args.browsers else HttpParticipant
        people.append(kind(args.url, args.admin_token, behaviour, args.trials))
    failures = []

    def take_part(person):
        try:
            person.run()
        except SimulationError as e:
            failures.append(str(e))
        except Exception as e:   # a fault of ours: one line here, the rest still run
            failures.append(f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}")
    threads = [threading.Thread(target=take_part, args=(p,), daemon=True) for p in people]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    answers = sum(len(p.answered) for p in people)
    print(f"{args.participants} simulated participants ({args.browsers} in Chromium) gave "
          f"{answers} answers")
    for f in failures:
        log.error("a participant stopped: %s", f)
    return EXIT_UNFINISHED if failures else None


# ----------------------------------------------------------------------------- analyze

def analyze(args):
    from esec_drake.human_study import analysis
    from esec_drake.human_study.store import ExperimentStore, StoreError
    from esec_drake.output_files import write_json
    check_input_file(args.db, "an experiment file")
    out_folder(args.out)
    outputs = Outputs([args.db])
    json_path = outputs.add(os.path.join(args.out, "human_study.json"), "--out")
    for name in analysis.FIGURES.values():
        outputs.add(os.path.join(args.out, name), "--out")
    try:
        store = ExperimentStore(args.db, read_only=True)
        config = store.config()
        if config is None:
            raise BadInput(f"{args.db}: no experiment was served from it yet")
        records = analysis.trial_records(store.answers(), store.stimuli())
    except StoreError as e:
        raise BadInput(str(e)) from None
    if args.action is not None and args.action not in config["actions"]:
        raise BadInput(f"--action: unknown action {args.action!r}; valid: "
                       f"{', '.join(config['actions'])}")
    summary = analysis.summarise(records, config["actions"])
    write_json(json_path, {"format": "esec-human-study/1", "config": config,
                           "summary": summary, "trials": records})
    wrote(json_path, "every counted trial, and the summary")
    if records:
        for path in analysis.write_figures(records, summary, args.out, args.action):
            wrote(path, "a human figure")
    else:
        log.warning("no counted trial answered yet: no figures")
    print(analysis.format_summary(summary))


if __name__ == "__main__":
    raise SystemExit(main())
