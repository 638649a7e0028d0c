"""Boxes of states where a T-S model is valid, and their sampling.

Holds :class:`Region`, :class:`OutsideRegionError` and the vertex order
shared by every model; models and designs are in the sibling modules.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Region", "OutsideRegionError", "vertex_bits"]


class OutsideRegionError(ValueError):
    """A state or premise lies outside the region where a T-S model is exact."""


def vertex_bits(p: int) -> NDArray:
    """Bits of the 2^p vertices, shape (2^p, p); the first premise is the MSB.

    Rule ``i`` takes premise ``j`` at its maximum when bit ``p - 1 - j`` of
    ``i`` is set: "min" before "max", the first premise slowest.

    Examples
    --------
    >>> vertex_bits(2).tolist()
    [[0, 0], [0, 1], [1, 0], [1, 1]]
    """
    return (np.arange(2**p)[:, None] >> np.arange(p - 1, -1, -1)) & 1


@dataclass(frozen=True)
class Region:
    """An axis-aligned box of states, where a T-S model is valid.

    Parameters
    ----------
    box : array_like, shape (n, 2)
        Lower and upper bound of each state component.
    name : str
        Label used in reports.

    Examples
    --------
    >>> r = Region.symmetric([1.0, 2.0])
    >>> r.box.tolist()
    [[-1.0, 1.0], [-2.0, 2.0]]
    >>> bool(r.contains([0.5, -2.0]))
    True
    """

    box: NDArray
    name: str = "region"

    def __post_init__(self) -> None:
        box = np.array(self.box, dtype=float)
        if box.ndim != 2 or box.shape[1] != 2:
            raise ValueError(f"box must have shape (n, 2), got {box.shape}")
        if not np.all(np.isfinite(box)):
            raise ValueError("box bounds must be finite")
        if np.any(box[:, 0] > box[:, 1]):
            raise ValueError("box lower bounds must not exceed upper bounds")
        box.setflags(write=False)
        object.__setattr__(self, "box", box)

    @classmethod
    def symmetric(cls, limits: Sequence[float], name: str = "region") -> Region:
        """Return the box |x_k| <= limits[k]."""
        lim = np.asarray(limits, dtype=float)
        if np.any(lim < 0):
            raise ValueError("limits must be non-negative")
        return cls(np.stack([-lim, lim], -1), name)

    @property
    def dim(self) -> int:
        """Number of state components."""
        return len(self.box)

    @property
    def is_centred(self) -> bool:
        """Whether the box is symmetric about the origin."""
        return bool(np.allclose(self.box[:, 0], -self.box[:, 1]))

    def contains(self, x: ArrayLike, rtol: float = 1e-12) -> NDArray:
        """Boolean mask: which states lie in the box (to a relative ``rtol``)."""
        x = np.asarray(x, dtype=float)
        slack = rtol * np.maximum(1.0, np.abs(self.box).max(axis=1))
        return np.all((x >= self.box[:, 0] - slack) & (x <= self.box[:, 1] + slack), -1)

    def sample(self, n: int, seed: int = 0) -> NDArray:
        """``n`` states drawn uniformly from the box (deterministic in ``seed``)."""
        rng = np.random.default_rng(seed)
        return rng.uniform(self.box[:, 0], self.box[:, 1], size=(n, len(self.box)))

    def corners(self) -> NDArray:
        """All 2^n corners of the box, shape (2^n, n), in :func:`vertex_bits` order."""
        return np.where(vertex_bits(self.dim) == 1, self.box[:, 1], self.box[:, 0])
