"""The connected parts of a system's coupling graph.

Two DOFs are linked when M, C or K has an entry between them; a part is a set of DOFs linked to one
another and to nothing else. A response to inputs acting on one part is zero on the others, so analyses
may solve the parts that matter on their own (:func:`railvib.analysis.frequency_response.frf_array`,
:meth:`railvib.sweep.batch.StackedSystem.part`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["PART_MAX_DOFS", "connected_parts", "reach"]

PART_MAX_DOFS = 128
"""Systems up to this size are split into their connected parts (a few dense products find them)."""


def connected_parts(links: np.ndarray) -> np.ndarray:
    """Each DOF's part (n,): the least index of the DOFs it is linked to, directly or through others.

    ``links`` (n, n) bool: an entry of M, C or K between two DOFs (either direction).
    """
    return reach(links).argmax(axis=1)


def reach(links: np.ndarray) -> np.ndarray:
    """Which DOFs each DOF reaches (n, n, bool, symmetric): itself and the DOFs linked to it, directly
    or through others; ``links`` as for :func:`connected_parts`."""
    n = links.shape[0]
    r = links | links.T
    r.reshape(-1)[::n + 1] = True  # each DOF reaches itself
    for _ in range(max(1, (n - 1).bit_length())):  # paths of length 2, 4, 8, ...: every DOF its part reaches
        r = r @ r  # a boolean product: OR of ANDs
    return r
