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
    """Every action the block world can simulate, read now (the ten of the paper's
    block-world study, the others of its Figure 5, and any a caller adds to ACTIONS)."""
    from esec_drake.block_world.figure5_actions import known_actions
    return list(known_actions())


def default_actions() -> list[str]:
    """The actions a study runs by default: the paper's ten (``actions.ACTIONS``)."""
    from esec_drake.block_world.actions import ACTIONS
    return list(ACTIONS)


def all_actions() -> list[str]:
    """``--actions all``: the 35 of the paper's Figure 5, in its caption's order."""
    from esec_drake.block_world.figure5_actions import figure5_actions
    return figure5_actions()
