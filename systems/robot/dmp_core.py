"""Discrete Dynamic Movement Primitives (numpy core; no Drake here).

The form of Pastor et al. 2009 / Ijspeert et al. 2013 that tolerates start == goal (the
hand's path of a shake starts and ends at the same place). One canonical system, the
phase x, drives d transformation systems, one per dimension:

    tau x' = -alpha_x x                                           x(0) = 1, x(tau) = 0.01
    tau v' = K (g - y) - D v - K (g - y0) x + K f(x)             v(0) = 0 (v = tau y')
    tau y' = v                                                    y(0) = y0
    f(x)   = sum_i psi_i(x) w_i x / sum_i psi_i(x),   psi_i(x) = exp(-h_i (x - c_i)^2)

K is the stiffness and D = 2 sqrt(K) the damping (critically damped); g the goal, y0 the
start and tau the duration. The forcing term f is not scaled by (g - y0), as in the
original Ijspeert 2002 form: there a zero (g - y0) would switch the learned shape off and
a small one would amplify it. Here the term -K (g - y0) x instead moves the spring's
attractor from y0 to g as the phase decays, so the system is invariant to translating
start and goal together, and a new goal adds a smooth, monotone, critically damped
transition to the demonstrated shape. The basis centres c_i = exp(-alpha_x i / (n - 1))
are spaced evenly in time; each width h_i makes psi_i fall to one half halfway to the
next centre.

``fit`` learns the weights from one demonstration by locally weighted regression;
``rollout`` integrates the systems over the whole motion at once (the robot's action is
planned, then timed, as one path: esec_drake.robot.dmp_trajectory_source). The phase is
advanced exactly (x(t + dt) = x(t) exp(-alpha_x dt / tau)); y and v by classical RK4
with the phase's exact values at the stages.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PHASE_AT_TAU = 0.01  # x(tau): the phase has decayed to 1 % when the motion should end
ALPHA_X = -np.log(PHASE_AT_TAU)  # ~4.605
STIFFNESS = 100.0  # K; the damping defaults to 2 sqrt(K) (critically damped)
N_BASIS = 30
MIN_SAMPLES = 3  # a second difference needs three samples
# Relative floor under each basis function's regression denominator: a basis function
# that sees (almost) no samples gets weight 0 instead of noise.
_REGRESSION_FLOOR = 1e-10


def _read_only(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


# ----------------------------------------------------------------------------- model

def basis_centres(n_basis: int, alpha_x: float = ALPHA_X) -> np.ndarray:
    """c_i = exp(-alpha_x i / (n - 1)): the phase at evenly spaced times 0 .. tau."""
    return np.exp(-alpha_x * np.linspace(0.0, 1.0, n_basis))


def basis_widths(centres: np.ndarray) -> np.ndarray:
    """h_i so that psi_i is one half halfway to the next centre (the last one copies its
    neighbour's width): exp(-h_i (dc_i / 2)^2) = 1/2."""
    spacing = np.abs(np.diff(centres))
    spacing = np.append(spacing, spacing[-1])
    return 4.0 * np.log(2.0) / spacing ** 2


def basis(centres: np.ndarray, widths: np.ndarray, phase) -> np.ndarray:
    """psi_i(x) = exp(-h_i (x - c_i)^2) for phases of any shape: (..., n_basis)."""
    x = np.asarray(phase, dtype=float)[..., None]
    return np.exp(-widths * (x - centres) ** 2)


def phase_at(t, tau: float, alpha_x: float = ALPHA_X) -> np.ndarray:
    """x(t) = exp(-alpha_x t / tau)."""
    return np.exp(-alpha_x * np.asarray(t, dtype=float) / tau)


@dataclass(frozen=True, eq=False)
class Dmp:
    """A learned discrete DMP of d dimensions (arrays read-only).

    ``weights`` (n_basis, d) of the forcing term; ``centres`` and ``widths`` (n_basis,) of
    the basis functions in phase; ``start`` (y0), ``goal`` (d,) and ``tau`` (seconds,
    including any ``rest`` of ``fit``) are the demonstration's, the defaults of
    ``rollout``.
    """

    weights: np.ndarray
    centres: np.ndarray
    widths: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    tau: float
    stiffness: float = STIFFNESS
    damping: float = 2.0 * np.sqrt(STIFFNESS)
    alpha_x: float = ALPHA_X

    def __post_init__(self):
        for name in ("weights", "centres", "widths", "start", "goal"):
            object.__setattr__(self, name, _read_only(getattr(self, name)))
        if self.weights.ndim != 2:
            raise ValueError(f"weights: need shape (n_basis, d), got {self.weights.shape}")
        n, d = self.weights.shape
        if self.centres.shape != (n,) or self.widths.shape != (n,):
            raise ValueError(f"centres {self.centres.shape} and widths {self.widths.shape}: "
                             f"need ({n},) like the weights")
        if self.start.shape != (d,) or self.goal.shape != (d,):
            raise ValueError(f"start {self.start.shape} and goal {self.goal.shape}: "
                             f"need ({d},)")
        if not (self.tau > 0 and self.stiffness > 0 and self.damping >= 0
                and self.alpha_x > 0):
            raise ValueError(f"need tau > 0, stiffness > 0, damping >= 0, alpha_x > 0; got "
                             f"{self.tau}, {self.stiffness}, {self.damping}, {self.alpha_x}")

    @property
    def n_dims(self) -> int:
        return self.weights.shape[1]


def forcing(dmp: Dmp, phase) -> np.ndarray:
    """f(x) = sum_i psi_i(x) w_i x / sum_i psi_i(x) for phases of any shape: (..., d)."""
    x = np.asarray(phase, dtype=float)
    # normalised through the largest exponent: far below the last centre (long after tau,
    # narrow basis functions) every psi_i underflows to 0 and the plain ratio is 0 / 0
    exponents = -dmp.widths * (x[..., None] - dmp.centres) ** 2
    psi = np.exp(exponents - exponents.max(axis=-1, keepdims=True))
    return (psi @ dmp.weights) * (x / psi.sum(axis=-1))[..., None]


def attractor(dmp: Dmp, phase, goal, start) -> np.ndarray:
    """Where the spring pulls at phase x: a(x) = g - (g - y0) x + f(x), (..., d).

    The transformation system is then a critically damped spring towards a moving point,
    tau v' = K (a(x) - y) - D v, linear in (y, v) with a time-varying input.
    """
    x = np.asarray(phase, dtype=float)
    return goal - (goal - start) * x[..., None] + forcing(dmp, x)


def _scaled_acceleration(dmp: Dmp, y, v, attraction) -> np.ndarray:
    """tau v' = K (a - y) - D v."""
    return dmp.stiffness * (attraction - y) - dmp.damping * v


# ----------------------------------------------------------------------------- learning

def _check_demonstration(times, positions) -> tuple[np.ndarray, np.ndarray]:
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float)
    if times.ndim != 1:
        raise ValueError(f"times: expected a 1-D array, got shape {times.shape}")
    if positions.ndim != 2 or positions.shape[0] != times.shape[0]:
        raise ValueError(f"positions: expected shape (len(times), d) = ({len(times)}, d), "
                         f"got {positions.shape}")
    if len(times) < MIN_SAMPLES:
        raise ValueError(f"a demonstration needs at least {MIN_SAMPLES} samples, got "
                         f"{len(times)}")
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(positions))):
        raise ValueError("times and positions must be finite")
    if np.any(np.diff(times) <= 0):
        k = int(np.argmax(np.diff(times) <= 0))
        raise ValueError(f"times must be strictly increasing; times[{k + 1}] = "
                         f"{times[k + 1]} follows times[{k}] = {times[k]}")
    return times - times[0], positions


def forcing_target(times, positions, velocities, accelerations, stiffness: float,
                   damping: float, alpha_x: float = ALPHA_X) -> tuple[np.ndarray, np.ndarray]:
    """The phase (N,) and the f (N, d) that make the transformation system follow the
    demonstration exactly: f = (tau^2 y'' + D tau y') / K - (g - y) + (g - y0) x."""
    tau = times[-1] - times[0]
    start, goal = positions[0], positions[-1]
    x = phase_at(times - times[0], tau, alpha_x)
    f = ((tau * tau * accelerations + damping * tau * velocities) / stiffness
         - (goal - positions) + (goal - start) * x[:, None])
    return x, f


def _with_rest(times: np.ndarray, positions: np.ndarray, rest: float):
    """The demonstration followed by ``rest`` seconds at its last position (sampled at its
    median spacing)."""
    if rest == 0:
        return times, positions
    spacing = np.median(np.diff(times))
    n = int(np.ceil(rest / spacing - 1e-9))
    extra = times[-1] + np.linspace(rest / n, rest, n)
    return (np.concatenate([times, extra]),
            np.vstack([positions, np.repeat(positions[-1:], n, axis=0)]))


def fit(times, positions, n_basis: int = N_BASIS, stiffness: float = STIFFNESS,
        damping: float | None = None, alpha_x: float = ALPHA_X, rest: float = 0.0) -> Dmp:
    """Learn a DMP from one demonstration: ``times`` (N,) strictly increasing seconds,
    ``positions`` (N, d). Start, goal and tau are the first sample, the last sample and
    the time between them; velocities and accelerations come from ``np.gradient``
    (second order, uneven spacing allowed; no smoothing, so pass a clean path).

    Locally weighted regression: per basis function i and dimension j, the weighted least
    squares of f_j(x) ~ w_ij s over the samples with weights psi_i(x) dt and s = x:
        w_ij = sum psi_i s f_j dt / sum psi_i s^2 dt
    (dt the time each sample stands for, so uneven sampling does not bias the fit).

    ``rest`` seconds at the goal are appended before fitting (tau includes them). A
    demonstration that ends while still decelerating leaves f non-zero at x = 0.01 (the
    last basis function averages the landing); after tau it then decays only as fast as
    the phase (time constant tau / alpha_x) and carries the system away from the goal and
    back, by up to 25 % of the path's extent for a 7 s shake that lands at tau. A rest of
    ~5 % of the duration (or a demonstration that ends with a short hold) removes that.
    """
    if int(n_basis) != n_basis or n_basis < 2:
        raise ValueError(f"n_basis: need an integer >= 2, got {n_basis}")
    if not (rest >= 0 and np.isfinite(rest)):
        raise ValueError(f"rest: need a finite value >= 0 seconds, got {rest}")
    damping = 2.0 * np.sqrt(stiffness) if damping is None else float(damping)
    times, positions = _with_rest(*_check_demonstration(times, positions), float(rest))
    velocities = np.gradient(positions, times, axis=0, edge_order=2)
    accelerations = np.gradient(velocities, times, axis=0, edge_order=2)
    x, f = forcing_target(times, positions, velocities, accelerations, stiffness, damping,
                          alpha_x)
    centres = basis_centres(int(n_basis), alpha_x)
    widths = basis_widths(centres)
    psi = basis(centres, widths, x) * np.gradient(times)[:, None]  # (N, n)
    numerator = (psi * x[:, None]).T @ f  # (n, d)
    denominator = psi.T @ (x * x)  # (n,)
    floor = _REGRESSION_FLOOR * denominator.max()
    weights = np.where(denominator[:, None] > floor,
                       numerator / np.maximum(denominator, floor)[:, None], 0.0)
    return Dmp(weights, centres, widths, positions[0], positions[-1], float(times[-1]),
               float(stiffness), damping, float(alpha_x))


# ----------------------------------------------------------------------------- integration

def _check_point(point, d: int, name: str) -> np.ndarray:
    point = np.asarray(point, dtype=float)
    if point.shape != (d,) or not np.all(np.isfinite(point)):
        raise ValueError(f"{name}: expected {d} finite values, got {point!r}")
    return point


def _check_positive(value: float, name: str) -> float:
    value = float(value)
    if not (value > 0 and np.isfinite(value)):
        raise ValueError(f"{name}: need a finite value > 0, got {value}")
    return value


def _rk4(dmp: Dmp, y, v, a0, a_half, a1, h: float):
    """One classical RK4 step of (y, v) over h = dt / tau, the attractor given at the
    step's start, middle and end (it depends on time only)."""
    k1y, k1v = v, _scaled_acceleration(dmp, y, v, a0)
    y2, v2 = y + 0.5 * h * k1y, v + 0.5 * h * k1v
    k2y, k2v = v2, _scaled_acceleration(dmp, y2, v2, a_half)
    y3, v3 = y + 0.5 * h * k2y, v + 0.5 * h * k2v
    k3y, k3v = v3, _scaled_acceleration(dmp, y3, v3, a_half)
    y4, v4 = y + h * k3y, v + h * k3v
    k4y, k4v = v4, _scaled_acceleration(dmp, y4, v4, a1)
    return (y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
            v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))


def _rk4_map(dmp: Dmp, h: float) -> tuple[np.ndarray, np.ndarray]:
    """The RK4 step as the linear map it is: [y, v]' = P [y, v] + Q [a0, a_half, a1]
    (P 2 x 2, Q 2 x 3, the same for every dimension), by stepping unit inputs."""
    unit = np.eye(5)
    y, v = _rk4(dmp, unit[0], unit[1], unit[2], unit[3], unit[4], h)
    m = np.stack([y, v])
    return m[:, :2], m[:, 2:]


@dataclass(frozen=True, eq=False)
class DmpRollout:
    """An integrated DMP (arrays read-only): ``times`` (T,) seconds from 0, ``positions``,
    ``velocities`` (dy/dt) and ``accelerations`` (d2y/dt2) (T, d), ``phase`` (T,)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    phase: np.ndarray

    def __post_init__(self):
        for name in ("times", "positions", "velocities", "accelerations", "phase"):
            object.__setattr__(self, name, _read_only(getattr(self, name)))


def rollout(dmp: Dmp, start=None, goal=None, tau=None, dt: float = 0.002,
            duration: float | None = None) -> DmpRollout:
    """Integrate from ``start`` at rest towards ``goal`` with duration ``tau`` (defaults:
    the demonstration's) for ``duration`` seconds (default tau), in steps of at most dt
    (shortened so that the last sample falls on ``duration``).

    The demonstration's own goal is reached at t = tau (up to the fit's error). A new goal
    g' adds the critically damped response to K (g' - g)(1 - x), which lags behind
    g' - g by about K / (sqrt(K) - alpha_x)^2 x(t) |g' - g| (3.4 x(t) with the defaults):
    3.4 % of the change at tau, 0.35 % at 1.5 tau, 0.03 % at 2 tau.

    Every step is one classical RK4 step of the transformation system, written as the
    linear map it is, with the attractor evaluated for all steps at once.
    """
    start = dmp.start if start is None else _check_point(start, dmp.n_dims, "start")
    goal = dmp.goal if goal is None else _check_point(goal, dmp.n_dims, "goal")
    tau = dmp.tau if tau is None else _check_positive(tau, "tau")
    duration = tau if duration is None else _check_positive(duration, "duration")
    # 1e-9: a duration that is a whole number of dt up to rounding keeps that dt
    n_steps = max(1, int(np.ceil(duration / _check_positive(dt, "dt") - 1e-9)))
    dt = duration / n_steps
    times = np.arange(n_steps + 1) * dt
    # the phase at every sample and half step, by repeated decay exactly as step() does
    decay = np.exp(-dmp.alpha_x * dt / tau)
    phase = np.cumprod(np.concatenate([[1.0], np.full(n_steps, decay)]))
    a = attractor(dmp, phase, goal, start)  # (T, d)
    a_half = attractor(dmp, phase[:-1] * np.sqrt(decay), goal, start)
    p, q = _rk4_map(dmp, dt / tau)
    # the input part of every step at once; only the 2 x 2 recursion remains a loop
    drive = np.einsum("ij,kjd->kid", q, np.stack([a[:-1], a_half, a[1:]], axis=1))
    z = np.empty((n_steps + 1, 2, dmp.n_dims))  # [y, v] per sample
    z[0] = np.stack([start, np.zeros(dmp.n_dims)])
    for k in range(n_steps):
        z[k + 1] = p @ z[k] + drive[k]
    positions, scaled_velocities = z[:, 0], z[:, 1]
    accelerations = _scaled_acceleration(dmp, positions, scaled_velocities, a) / (tau * tau)
    return DmpRollout(times, positions, scaled_velocities / tau, accelerations, phase)
