// The experiment's page: consent, then trial after trial (the server says which is next),
// each answer sent and acknowledged before the next trial is asked for. The participant's
// token is kept in localStorage (and may be given as ?p=TOKEN), so a reload or a closed
// tab continues at the first trial not yet answered.
"use strict";

const AGE_RANGES = ["18-24", "25-34", "35-44", "45-54", "55-64", "65+"];
const TOKEN_KEY = "esec-human-study-token";
const $ = (id) => document.getElementById(id);

const state = {token: null, status: null, trial: null, player: null, press: null,
               shownAt: null, phase: "idle"};
window.esecState = state;   // read by the scripted participants of `simulate`

function show(id) {
  for (const s of document.querySelectorAll("main > section")) s.hidden = s.id !== id;
}

function say(text) { $("message").textContent = text || ""; }

function label(action) { return action.replace(/_/g, " "); }

async function api(method, path, body) {
  const init = {method, headers: {"Content-Type": "application/json"}};
  if (body !== undefined) init.body = JSON.stringify(body);
  const response = await fetch(path, init);
  let data = null;
  try { data = await response.json(); } catch (e) {
    // a 2xx cut off (the server died while it replied) is no answer: persist asks again
    if (response.ok) throw new Error("the reply was cut off");
  }
  if (!response.ok) {
    const err = new Error((data && data.error) || `HTTP ${response.status}`);
    err.status = response.status;
    throw err;
  }
  return data;
}

// A request that must get through (the server may be restarting): retried every second
// for as long as the network fails or the server answers 5xx; a 4xx is the answer.
async function persist(method, path, body) {
  for (let attempt = 0; ; attempt++) {
    try {
      const data = await api(method, path, body);
      say("");
      return data;
    } catch (err) {
      if (err.status !== undefined && err.status < 500) throw err;
      say("Reconnecting to the server...");
      await new Promise((r) => setTimeout(r, Math.min(1000, 100 * (attempt + 1))));
    }
  }
}

async function start() {
  const fromUrl = new URLSearchParams(location.search).get("p");
  if (fromUrl) localStorage.setItem(TOKEN_KEY, fromUrl);
  state.token = localStorage.getItem(TOKEN_KEY);
  if (state.token) {
    try {
      state.status = await persist("GET", `/api/participants/${encodeURIComponent(state.token)}`);
    } catch (err) {   // unknown here (another experiment file): start afresh
      localStorage.removeItem(TOKEN_KEY);
      state.token = null;
    }
  }
  if (!state.token) return consent();
  next();
}

function consent() {
  const select = document.querySelector("select[name=age_range]");
  for (const a of AGE_RANGES) select.add(new Option(a, a));
  show("consent");
  state.phase = "consent";
  $("consent-form").onsubmit = async (event) => {
    event.preventDefault();
    const form = new FormData(event.target);
    const body = {age_range: form.get("age_range") || null, handedness: form.get("handedness") || null};
    $("agree").disabled = true;
    try {
      const joined = await persist("POST", "/api/participants", body);
      state.token = joined.token;
      localStorage.setItem(TOKEN_KEY, joined.token);
      state.status = joined;
      next();
    } catch (err) {
      say(err.message);
      $("agree").disabled = false;
    }
  };
}

async function next() {
  try {
    await showNext();
  } catch (err) {   // the server refused (another tab moved on, a bad token): say so
    say(`${err.message}. Reload the page to continue.`);
  }
}

async function showNext() {
  const st = state.status;
  if (st.done) {
    state.phase = "done";
    show("done");
    return;
  }
  const data = await persist("GET", `/api/participants/${encodeURIComponent(state.token)}/trials/${st.next}`);
  state.trial = data.trial;
  state.player = new Player($("stage"), data.stimulus);
  state.press = null;
  const t = data.trial;
  const where = t.training ? `Practice scene ${t.index + 1} of ${st.training}`
    : `Scene ${t.index - st.training + 1} of ${st.total - st.training}`;
  $("progress").textContent = where;
  $("trial-label").textContent = where;
  buildPanel(st.actions, t.highlight);
  state.phase = "ready";
  show("ready");
}

function buildPanel(actions, highlight) {
  const box = $("choices");
  box.replaceChildren();
  for (const a of actions) {
    const b = document.createElement("button");
    b.textContent = label(a);
    b.dataset.action = a;
    b.disabled = true;
    if (a === highlight) b.classList.add("highlight");
    b.onclick = () => choose(a);
    box.appendChild(b);
  }
  // training: the panel is there from the start, the action shown highlighted
  $("panel").hidden = !highlight;
}

function play() {
  if (state.phase !== "ready") return;
  state.phase = "playing";
  show("trial");
  $("hint").hidden = false;
  state.shownAt = Date.now();
  state.player.play(() => ask(null));
}

function press(event) {
  if (state.phase !== "playing") return;
  const p = state.player.press(event);
  if (p) ask(p);
}

function ask(p) {
  if (state.phase !== "playing") return;
  state.phase = "asking";
  state.press = p;
  state.pressedAt = p ? Date.now() : null;
  $("hint").hidden = true;
  $("panel").hidden = false;
  for (const b of document.querySelectorAll("#choices button")) b.disabled = false;
}

async function choose(action) {
  if (state.phase !== "asking") return;
  state.phase = "sending";
  for (const b of document.querySelectorAll("#choices button")) b.disabled = true;
  const p = state.press;
  const body = {
    press_time: p ? p.press_time : null, chosen: action,
    client: {shown_at: state.shownAt, pressed_at: state.pressedAt, answered_at: Date.now(),
             press_frame: p ? p.frame : null, press_elapsed_ms: p ? p.elapsed_ms : null},
  };
  const path = `/api/participants/${encodeURIComponent(state.token)}/trials/${state.trial.index}/answer`;
  try {
    const r = await persist("POST", path, body);
    state.status = {...state.status, next: r.next, done: r.done};
  } catch (err) {
    if (err.status !== 409) {   // refused: say why, and let the participant try again
      say(err.message);
      state.phase = "asking";
      for (const b of document.querySelectorAll("#choices button")) b.disabled = false;
      return;
    }
    // answered already (in another tab): continue where the server is
    state.status = await persist("GET", `/api/participants/${encodeURIComponent(state.token)}`);
  }
  next();
}

document.addEventListener("keydown", (event) => {
  if (event.code !== "Space" || event.repeat) return;
  if (state.phase === "ready") { event.preventDefault(); play(); }
  else if (state.phase === "playing") { event.preventDefault(); press(event); }
});
$("ready").addEventListener("pointerdown", () => play());
$("stage").addEventListener("pointerdown", (event) => press(event));

start();
