"""Which variants the study simulates: evaluation and training ids, each trial's noise
seed, and the block world's actions.

Evaluation variants are ``seed * EVAL_BASE + 0 .. N-1``; training variants (for the
template libraries, never evaluated) are ``TRAIN_OFFSET + seed * EVAL_BASE + 0 .. T-1``.
"""
from __future__ import annotations

import zlib

EVAL_BASE = 100000          # evaluation variant = seed * EVAL_BASE + i
TRAIN_OFFSET = 50000        # training variant = TRAIN_OFFSET + seed * EVAL_BASE + i


def eval_variants(seed: int, n: int) -> list[int]:
    """The ``n`` evaluation variant ids of ``seed``."""
    return [seed * EVAL_BASE + i for i in range(n)]


def train_variants(seed: int, n: int) -> list[int]:
    """The ``n`` training variant ids of ``seed`` (disjoint from every evaluation id)."""
    return [TRAIN_OFFSET + seed * EVAL_BASE + i for i in range(n)]


def noise_seed(action: str, variant: int) -> int:
    """The depth-noise seed of one trial, ``crc32("<action>/<variant>")``: independent of
    the noise level (common random numbers across the sweep)."""
    return zlib.crc32(f"{action}/{variant}".encode())


def available_actions() -> list[str]:
    """The actions of the block world, read now (others add to ACTIONS over time)."""
    from esec_drake.block_world.actions import ACTIONS
    return list(ACTIONS)
