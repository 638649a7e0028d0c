"""Interval arithmetic with first derivatives, for bounds proven on a box.

Holds :class:`IntervalDual` (an enclosure of a value and of its gradient,
on mpmath's outward-rounded intervals), :data:`INTERVAL_BACKEND` (``sin``,
``cos`` for code written on a backend ``xp``) and :func:`slope_of_sine`.
What to bound is left to the caller (see :mod:`tspaper.arm.sampling`).
"""

from __future__ import annotations

from types import SimpleNamespace

from mpmath import iv

__all__ = ["IntervalDual", "INTERVAL_BACKEND", "slope_of_sine", "box_variables"]


def _iv(v):
    return v if isinstance(v, iv.mpf) else iv.mpf(v)


class IntervalDual:
    """An interval enclosure of f and of ∇f over a box (forward mode).

    Parameters
    ----------
    value : interval or float
    grad : tuple of intervals or floats
    """

    __slots__ = ("value", "grad")

    def __init__(self, value, grad):
        self.value = _iv(value)
        self.grad = tuple(_iv(g) for g in grad)

    @staticmethod
    def _lift(other, n):
        if isinstance(other, IntervalDual):
            return other
        return IntervalDual(other, (0,) * n)

    def __add__(self, o):
        o = self._lift(o, len(self.grad))
        return IntervalDual(
            self.value + o.value, tuple(a + b for a, b in zip(self.grad, o.grad))
        )

    __radd__ = __add__

    def __neg__(self):
        return IntervalDual(-self.value, tuple(-g for g in self.grad))

    def __sub__(self, o):
        return self + (-self._lift(o, len(self.grad)))

    def __rsub__(self, o):
        return self._lift(o, len(self.grad)) - self

    def __mul__(self, o):
        o = self._lift(o, len(self.grad))
        return IntervalDual(
            self.value * o.value,
            tuple(a * o.value + self.value * b for a, b in zip(self.grad, o.grad)),
        )

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = self._lift(o, len(self.grad))
        if 0 in o.value:
            raise ZeroDivisionError("the divisor's interval contains zero")
        inv = 1 / o.value
        return IntervalDual(
            self.value * inv,
            tuple(
                (a * o.value - self.value * b) * inv * inv
                for a, b in zip(self.grad, o.grad)
            ),
        )

    def __rtruediv__(self, o):
        return self._lift(o, len(self.grad)) / self

    def bound(self) -> float:
        """Max |f| over the box."""
        return float(max(abs(self.value.a), abs(self.value.b)))

    def grad_bounds(self) -> list[float]:
        """Max |∂f/∂x_c| over the box, per variable."""
        return [float(max(abs(g.a), abs(g.b))) for g in self.grad]


def _sin(d):
    if not isinstance(d, IntervalDual):
        return iv.sin(_iv(d))
    c = iv.cos(d.value)
    return IntervalDual(iv.sin(d.value), tuple(c * g for g in d.grad))


def _cos(d):
    if not isinstance(d, IntervalDual):
        return iv.cos(_iv(d))
    s = iv.sin(d.value)
    return IntervalDual(iv.cos(d.value), tuple(-s * g for g in d.grad))


INTERVAL_BACKEND = SimpleNamespace(sin=_sin, cos=_cos)


def slope_of_sine(q: IntervalDual, q_star: float) -> IntervalDual:
    """σ(q) = (sin q − sin q*)/(q − q*) (cos q* at q = q*), with its derivative.

    σ = ∫₀¹ cos(q* + t(q − q*)) dt and σ' = −∫₀¹ t sin(q* + t(q − q*)) dt,
    so over the hull H of q* and the interval of q, σ ∈ cos(H) and
    σ' ∈ −sin(H)/2: valid where q − q* contains zero.
    """
    lo = min(float(q.value.a), q_star)
    hi = max(float(q.value.b), q_star)
    hull = iv.mpf([lo, hi])
    value = iv.cos(hull)
    slope = -iv.sin(hull) / 2
    return IntervalDual(value, tuple(slope * g for g in q.grad))


def box_variables(lo, hi) -> list[IntervalDual]:
    """Return the coordinates x_c ∈ [lo_c, hi_c] of a box as interval duals (∇x_c = e_c)."""
    n = len(lo)
    return [
        IntervalDual(
            iv.mpf([float(a), float(b)]), tuple(1 if k == c else 0 for k in range(n))
        )
        for c, (a, b) in enumerate(zip(lo, hi))
    ]
