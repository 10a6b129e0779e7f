"""The timing rule of the two-agent game (the paper's Figure 4 and Table 2): one definition,
used by the chaining statistics (``esec chain``, esec_drake.cli.chain) and by the robot Sequencer.

Two agents alternate through a sequence of actions: agent 1 performs actions 0, 2, 4,
agent 2 actions 1, 3. The agent of action k+1 starts it when it has recognised action k
(``trigger[k]`` seconds after action k started: the prediction moment with ESEC or SEC
prediction, the whole duration without prediction), and never before its own previous
action, k-1, has ended:

    start[0] = 0
    start[k+1] = max(start[k] + trigger[k], end[k-1])          (end[-1] = 0)
    end[k] = start[k] + duration[k]

The sequence is complete when its last action to finish has ended: max_k end[k]. Without
prediction that is the sum of the durations.
"""
from __future__ import annotations

import numpy as np


def next_start(start_current, trigger_current, own_previous_end):
    """When the observing agent starts its next action (scalars or arrays, seconds)."""
    return np.maximum(np.asarray(start_current) + trigger_current, own_previous_end)


def schedule(durations: np.ndarray, triggers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and ends of every action; arrays (..., n) in seconds, the last axis the order.

    ``triggers[..., k]`` is when, after action k started, the next agent may react; it is
    clipped to the action's duration (a prediction after the end is no prediction).
    """
    durations = np.asarray(durations, dtype=float)
    triggers = np.asarray(triggers, dtype=float)
    if durations.shape != triggers.shape:
        raise ValueError(f"durations {durations.shape} and triggers {triggers.shape} differ")
    triggers = np.minimum(triggers, durations)
    if np.any(durations <= 0) or np.any(triggers < 0):
        raise ValueError("durations must be > 0 and triggers >= 0")
    starts = np.zeros_like(durations)
    ends = np.zeros_like(durations)
    ends[..., 0] = durations[..., 0]
    for k in range(1, durations.shape[-1]):
        own_previous_end = ends[..., k - 2] if k >= 2 else 0.0
        starts[..., k] = next_start(starts[..., k - 1], triggers[..., k - 1], own_previous_end)
        ends[..., k] = starts[..., k] + durations[..., k]
    return starts, ends


def completion_time(durations: np.ndarray, triggers: np.ndarray) -> np.ndarray:
    """The time at which every action of the sequence has ended (..., seconds)."""
    return schedule(durations, triggers)[1].max(axis=-1)


def percent_time_saved(chain_times, no_prediction_times) -> float:
    """Table 2's P of a sequence: (1 - T_chain / T_no_prediction) * 100, on the means, the
    share of the no-prediction completion time that prediction saves."""
    return float((1.0 - np.mean(chain_times) / np.mean(no_prediction_times)) * 100.0)
