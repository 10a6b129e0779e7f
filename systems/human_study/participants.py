"""Scripted participants: they take the experiment as people would, through the same
server, and press at the ESEC's prediction moment plus a delay of their own.

Each participant draws a delay (lognormal around ``delay`` seconds, 0 for none) and an
accuracy; in a counted trial they press ``delay`` after the ESEC's prediction moment (or
after the chain's last column if the ESEC did not get it right), in a training trial
``delay`` after the scene starts, and they pick the right action with probability
``accuracy``. The ESEC's moments of each participant's trials come from the server's
admin endpoint (the page itself is told nothing that names the stimulus).

Two kinds, sharing that behaviour:

* ``BrowserParticipant`` drives the real page in headless Chromium (Playwright, with
  Debian's ``chromium``): it starts each scene with the space bar, presses it when the
  page shows the frame it aims for (in a counted trial from inside the page's animation
  frame, so that no round trip delays it), and clicks its answer; the page's own clock
  measures the press.
* ``HttpParticipant`` speaks the page's JSON API directly (many at once), retrying what
  a restarting server did not answer, as the page does.
"""
from __future__ import annotations

import http.client
import json
import math
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field

import numpy as np

from esec_drake.human_study.analysis import SAME_FRAME

CHROMIUM = "/usr/bin/chromium"
RETRY_FOR = 60.0   # s: how long a participant waits for a server that does not answer


class SimulationError(Exception):
    """A participant could not go on (one line)."""


def request_json(url: str, method: str = "GET", body=None, headers=None,
                 retry_for: float = 0.0) -> dict:
    """One JSON request; a server that does not answer (refused, reset, cut off mid-reply,
    a 5xx) is asked again for ``retry_for`` s. A 4xx is an answer: SimulationError."""
    data = None if body is None else json.dumps(body).encode()
    headers = {"Content-Type": "application/json", **(headers or {})}
    deadline = time.monotonic() + retry_for
    while True:
        request = urllib.request.Request(url, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                return json.load(r)
        except urllib.error.HTTPError as e:
            if e.code < 500:
                raise SimulationError(f"{method} {url}: {e.code} {_error_text(e)}") from None
            failure = f"{e.code}"
        # HTTPException: the server died while it replied (IncompleteRead, a bad status line)
        except (urllib.error.URLError, http.client.HTTPException, OSError, ValueError) as e:
            failure = _reason(e)
        if time.monotonic() > deadline:
            waited = f" for {retry_for:.0f} s" if retry_for else ""
            raise SimulationError(f"{url}: no experiment server answers{waited} ({failure})")
        time.sleep(0.2)


def admin_get(url: str, path: str, token: str, retry_for: float = 0.0) -> dict:
    return request_json(url.rstrip("/") + path, headers={"Authorization": f"Bearer {token}"},
                        retry_for=retry_for)


def _reason(e) -> str:
    return str(getattr(e, "reason", e))


def _error_text(e: urllib.error.HTTPError) -> str:
    try:
        return json.loads(e.read()).get("error", "")
    except (ValueError, AttributeError, OSError):
        return ""


@dataclass
class Behaviour:
    """How one scripted participant answers."""

    delay: float
    accuracy: float
    rng: np.random.Generator = field(repr=False)

    @staticmethod
    def draw(rng: np.random.Generator, delay: float, accuracy: float) -> "Behaviour":
        d = 0.0 if delay == 0 else float(delay * math.exp(rng.normal(0.0, 0.35)))
        a = accuracy if accuracy >= 1.0 else float(np.clip(rng.normal(accuracy, 0.03), 0, 1))
        return Behaviour(d, a, rng)

    def target(self, timing: dict, training: bool) -> float | None:
        """When to press, s on the stimulus's clock; None: not before the scene ends."""
        jitter = 0.0 if self.delay == 0 else float(self.rng.normal(0.0, 0.1 * self.delay))
        if training:
            return min(timing["duration"], max(0.0, timing["t0"] + self.delay + jitter))
        pred = timing["prediction"]
        moment = pred["t"] if pred["action"] == timing["action"] and pred["t"] is not None \
            else timing["columns"][-1]
        t = max(0.0, moment + self.delay + jitter)
        return None if t > timing["duration"] else t

    def choose(self, action: str, actions: list[str]) -> str:
        if self.rng.random() < self.accuracy:
            return action
        return str(self.rng.choice([a for a in actions if a != action]))


def frame_at_or_after(t: float, fps: float) -> float:
    """The time of the first frame at or after ``t`` (what the page shows then); times
    within ``SAME_FRAME`` of a frame are that frame (they are written to 6 decimals)."""
    return math.ceil((t - SAME_FRAME) * fps) / fps


class HttpParticipant:
    """One participant through the JSON API; ``answered`` lists what the server took."""

    def __init__(self, url: str, admin_token: str, behaviour: Behaviour,
                 trials: int | None = None, pace: float = 0.0, fps: float = 30.0):
        self.url, self.admin_token, self.b = url.rstrip("/"), admin_token, behaviour
        self.trials, self.pace, self.fps = trials, pace, fps
        self.token = None
        self.answered: list[dict] = []
        self.duplicates = 0

    def _call(self, method: str, path: str, body=None) -> dict:
        return request_json(self.url + path, method, body, retry_for=RETRY_FOR)

    def run(self) -> None:
        joined = self._call("POST", "/api/participants", {})
        self.token, status = joined["token"], joined
        plan = admin_get(self.url, f"/api/admin/participants/{self.token}/plan", self.admin_token,
                         retry_for=RETRY_FOR)
        counted = 0
        while not status["done"] and (self.trials is None or counted < self.trials):
            index = status["next"]
            trial = self._call("GET", f"/api/participants/{self.token}/trials/{index}")["trial"]
            target = self.b.target(plan[index], trial["training"])
            press = None if target is None else frame_at_or_after(target, self.fps)
            body = {"press_time": press, "chosen": self.b.choose(plan[index]["action"],
                                                                 status["actions"]),
                    "client": {"simulated": "http"}}
            if self.pace:
                time.sleep(self.pace)
            r = self._call("POST", f"/api/participants/{self.token}/trials/{index}/answer", body)
            if not r["stored"]:
                self.duplicates += 1
            self.answered.append({"index": index, **body})
            status = {**status, "next": r["next"], "done": r["done"]}
            counted += not trial["training"]


# Waits, frame by frame, until the player shows the aim (or the scene ends), then presses
# the space bar on the page: resolves whether it pressed.
IN_PAGE_PRESS = f"""(t) => new Promise((resolve) => {{
  const look = () => {{
    const st = window.esecState;
    if (st.phase !== "playing") return resolve(false);
    if (t !== null && st.player.time >= t - {SAME_FRAME}) {{
      document.dispatchEvent(new KeyboardEvent("keydown", {{code: "Space", key: " ",
                                                            bubbles: true}}));
      return resolve(true);
    }}
    requestAnimationFrame(look);
  }};
  requestAnimationFrame(look);
}})"""


class BrowserParticipant:
    """One participant through the real page in headless Chromium. ``reload_after``:
    reload the page after that many answers (a closed tab, reopened); ``on_answer(n)`` is
    called after the n-th answer (a test restarts the server there)."""

    def __init__(self, url: str, admin_token: str, behaviour: Behaviour,
                 trials: int | None = None, reload_after: int | None = None, on_answer=None,
                 executable: str = CHROMIUM):
        self.url, self.admin_token, self.b = url.rstrip("/") + "/", admin_token, behaviour
        self.trials = trials
        self.reload_after, self.on_answer, self.executable = reload_after, on_answer, executable
        self.answered: list[dict] = []
        self.pressed: list[dict] = []   # per press: the aim and what the page measured

    def run(self) -> None:
        try:
            from playwright.sync_api import Error as PlaywrightError
            from playwright.sync_api import sync_playwright
        except ImportError:
            raise SimulationError("browser participants need Playwright (pip install "
                                  "playwright), or use --browsers 0") from None
        try:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=self.executable, headless=True)
                try:
                    self._session(browser.new_page())
                finally:
                    browser.close()
        except PlaywrightError as e:
            raise SimulationError(f"the browser: {str(e).splitlines()[0]}") from None

    def _wait_phase(self, page, *phases, timeout=RETRY_FOR * 1000) -> str:
        page.wait_for_function("(ps) => window.esecState && ps.includes(window.esecState.phase)",
                               arg=list(phases), timeout=timeout)
        return page.evaluate("window.esecState.phase")

    def _session(self, page) -> None:
        page.goto(self.url)
        if self._wait_phase(page, "consent", "ready", "done") == "consent":
            page.select_option("select[name=age_range]", "25-34")
            page.select_option("select[name=handedness]", "right")
            page.click("#agree")
        self._wait_phase(page, "ready", "done")
        token = page.evaluate("window.esecState.token")
        plan = admin_get(self.url, f"/api/admin/participants/{token}/plan", self.admin_token,
                         retry_for=RETRY_FOR)
        counted = 0
        while True:
            if self._wait_phase(page, "ready", "done") == "done":
                return
            if self.trials is not None and counted >= self.trials:
                return
            trial = page.evaluate("window.esecState.trial")
            actions = page.evaluate("window.esecState.status.actions")
            timing = plan[trial["index"]]
            target = self.b.target(timing, trial["training"])
            page.keyboard.press("Space")                        # start the scene
            self._wait_phase(page, "playing", "asking")
            if trial["training"]:
                # a key press through the browser's input, when the page shows the aim
                page.wait_for_function(
                    "(t) => window.esecState.phase !== 'playing' || "
                    f"window.esecState.player.time >= t - {SAME_FRAME}", arg=target,
                    polling="raf", timeout=(timing["duration"] + 30) * 1000)
                if page.evaluate("window.esecState.phase") == "playing":
                    page.keyboard.press("Space")
            else:
                # a counted trial: the press at the first frame at or after the aim exactly,
                # a keydown dispatched in the page's own animation frame (the round trips
                # of a key sent from here can take a few frames on a busy machine); none:
                # the scene plays to its end
                page.evaluate(IN_PAGE_PRESS, target)
            self._wait_phase(page, "asking")
            measured = page.evaluate("window.esecState.press")
            if measured is not None:
                self.pressed.append({"index": trial["index"], "target": target, **measured})
            chosen = self.b.choose(timing["action"], actions)
            page.click(f"#choices button[data-action='{chosen}']")
            self._wait_phase(page, "ready", "done", "playing")
            self.answered.append({"index": trial["index"], "chosen": chosen,
                                  "press_time": None if measured is None else measured["press_time"]})
            counted += not trial["training"]
            if self.on_answer is not None:
                self.on_answer(len(self.answered))
            if self.reload_after is not None and len(self.answered) == self.reload_after:
                page.reload()
