// The stimulus player: draws the block world's boxes as the study's camera sees them,
// frame by frame on the stimulus's own clock (frame k is at k / fps seconds), and says
// which frame was on the screen when the participant pressed.
//
// A stimulus (from /api/participants/TOKEN/trials/K) has camera {R_WC, p_WC, fov_y_deg,
// width, height}, fps, duration, objects [{kind, size, colour, shape}] and frames:
// frames[k][i] = [x, y, z] (mm) of object i's centre, then [qw, qx, qy, qz] (1e-4) if it
// is turned, or null while it does not exist.
"use strict";

const LIGHT = normalise([0.3, -0.5, 0.8]);   // world direction towards the light

function normalise(v) {
  const n = Math.hypot(v[0], v[1], v[2]);
  return [v[0] / n, v[1] / n, v[2] / n];
}

function rotate(q, v) {   // q = [w, x, y, z], unit
  const [w, x, y, z] = q;
  const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz),
          v[2] + w * tz + (x * ty - y * tx)];
}

// the six faces of a box, as corner indices (corner bit 0: +x, bit 1: +y, bit 2: +z) and
// their outward normals in the box's frame
const FACES = [
  {corners: [0, 2, 6, 4], normal: [-1, 0, 0]}, {corners: [1, 5, 7, 3], normal: [1, 0, 0]},
  {corners: [0, 4, 5, 1], normal: [0, -1, 0]}, {corners: [2, 3, 7, 6], normal: [0, 1, 0]},
  {corners: [0, 1, 3, 2], normal: [0, 0, -1]}, {corners: [4, 6, 7, 5], normal: [0, 0, 1]},
];

class Player {
  constructor(canvas, stimulus) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.s = stimulus;
    const cam = stimulus.camera;
    this.R = cam.R_WC;   // rows of R_WC: world = R c + p
    this.p = cam.p_WC;
    this.f = 0.5 * canvas.height / Math.tan(cam.fov_y_deg * Math.PI / 360);
    this.frame = -1;      // the frame on the screen
    this.playing = false;
    this.start = null;    // performance clock (ms) of frame 0
    this.onEnd = null;
  }

  // the stimulus's clock: the time of the frame on the screen (-Infinity before frame 0)
  get time() { return this.frame < 0 ? -Infinity : this.frame / this.s.fps; }

  toCamera(w) {           // c = R_WC^T (w - p_WC)
    const d = [w[0] - this.p[0], w[1] - this.p[1], w[2] - this.p[2]];
    const R = this.R;
    return [R[0][0] * d[0] + R[1][0] * d[1] + R[2][0] * d[2],
            R[0][1] * d[0] + R[1][1] * d[1] + R[2][1] * d[2],
            R[0][2] * d[0] + R[1][2] * d[1] + R[2][2] * d[2]];
  }

  project(c) {
    return [this.f * c[0] / c[2] + this.canvas.width / 2, this.f * c[1] / c[2] + this.canvas.height / 2];
  }

  draw(k) {
    const ctx = this.ctx, s = this.s;
    ctx.fillStyle = "#dfe6ec";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    const eye = this.p;
    const polys = [];
    s.objects.forEach((obj, i) => {
      const cell = s.frames[k][i];
      if (cell === null) return;
      const centre = [cell[0] / 1000, cell[1] / 1000, cell[2] / 1000];
      const q = cell.length > 3 ? [cell[3] / 1e4, cell[4] / 1e4, cell[5] / 1e4, cell[6] / 1e4] : null;
      const half = obj.size.map((v) => v / 2);
      const corners = [];
      for (let b = 0; b < 8; b++) {
        let v = [(b & 1 ? 1 : -1) * half[0], (b & 2 ? 1 : -1) * half[1], (b & 4 ? 1 : -1) * half[2]];
        if (q) v = rotate(q, v);
        corners.push([centre[0] + v[0], centre[1] + v[1], centre[2] + v[2]]);
      }
      const open = obj.shape === "container";   // open at the top: its inside shows
      const faces = [];
      for (const face of FACES) {
        if (open && face.normal[2] === 1) continue;
        const n = q ? rotate(q, face.normal) : face.normal;
        const mid = face.corners.reduce((a, c) => [a[0] + corners[c][0] / 4, a[1] + corners[c][1] / 4,
                                                   a[2] + corners[c][2] / 4], [0, 0, 0]);
        const towards = (eye[0] - mid[0]) * n[0] + (eye[1] - mid[1]) * n[1] + (eye[2] - mid[2]) * n[2];
        if (towards <= 0 && !open) continue;   // a solid box's back faces are hidden
        const cam = face.corners.map((c) => this.toCamera(corners[c]));
        if (cam.some((c) => c[2] <= 0.01)) continue;
        const light = Math.max(0, n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]);
        const shade = towards > 0 ? 0.55 + 0.45 * light : 0.45;   // an inner wall is in shadow
        faces.push({pts: cam.map((c) => this.project(c)), depth: this.toCamera(mid)[2], shade});
      }
      faces.sort((a, b) => b.depth - a.depth);
      // the table first, then objects far to near (boxes of this world do not interpenetrate)
      const depth = obj.kind === "ground" ? Infinity : this.toCamera(centre)[2];
      polys.push({depth, faces, colour: obj.colour});
    });
    polys.sort((a, b) => b.depth - a.depth);
    for (const poly of polys) {
      for (const face of poly.faces) {
        const [r, g, b] = poly.colour.map((c) => Math.round(255 * Math.min(1, c * face.shade)));
        ctx.fillStyle = `rgb(${r},${g},${b})`;
        ctx.strokeStyle = "rgba(0,0,0,0.25)";
        ctx.beginPath();
        face.pts.forEach((pt, j) => (j ? ctx.lineTo(pt[0], pt[1]) : ctx.moveTo(pt[0], pt[1])));
        ctx.closePath();
        ctx.fill();
        ctx.stroke();
      }
    }
  }

  play(onEnd) {
    this.onEnd = onEnd;
    this.playing = true;
    this.canvas.classList.remove("gone");
    const step = (ts) => {
      if (!this.playing) return;
      if (this.start === null) this.start = ts;
      const k = Math.floor((ts - this.start) * this.s.fps / 1000 + 1e-6);
      if (k >= this.s.frames.length) {   // the last frame has been on the screen its time
        this.stop();
        if (this.onEnd) this.onEnd();
        return;
      }
      if (k !== this.frame) {
        this.draw(k);
        this.frame = k;
      }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  stop() {
    this.playing = false;
    this.canvas.classList.add("gone");
  }

  // The participant pressed (event: the key or pointer event): the scene goes at once.
  // Returns the press on the stimulus's clock: the frame on the screen, and the time
  // of the event itself since frame 0 (ms, the same performance clock).
  press(event) {
    if (!this.playing || this.frame < 0) return null;   // nothing shown yet: not a press
    this.stop();
    return {press_time: this.frame / this.s.fps, frame: this.frame,
            elapsed_ms: event.timeStamp - this.start};
  }
}

window.Player = Player;
