"""Tracking controllers: PID, T-S PDC with feedforward, computed torque.

Each controller is called as ``controller(k, x, ref, dt)``: sample index,
measured state, the sampled :class:`tspaper.trajectory.Reference`, and the
sampling period; it returns joint torques and knows nothing of the friction.
``prepare(ref)`` precomputes what depends on the reference alone. Synthesis of the PDC gains is in
:mod:`tspaper.lmi`; the closed loop is run by :mod:`tspaper.simulate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from . import dynamics, paper

__all__ = ["PID", "PDCTracking", "ComputedTorque", "standard_controllers",
           "tracking_design", "TRACKING_ALPHA", "TRACKING_GAIN_BOUND", "CT_BANDWIDTH"]

#: Decay rate and gain bound of the T-S tracking design (gravity compensated).
TRACKING_ALPHA = 0.5
TRACKING_GAIN_BOUND = 300.0
#: Natural frequency (rad/s) of the computed-torque error dynamics, ζ = 1.
CT_BANDWIDTH = 10.0


@dataclass
class PID:
    """u = K_P e + K_I ∫e dt + K_D ė (+ G(q)), e = q_d − q, per joint.

    The paper prints K_P = −81.5, K_I = −6.34, K_D = −124.5 for an error
    defined as q − q_d; with e = q_d − q the same law has positive gains.
    """

    kp: float = -paper.PID_GAINS["KP"]
    ki: float = -paper.PID_GAINS["KI"]
    kd: float = -paper.PID_GAINS["KD"]
    params: object = None
    gravity_compensation: bool = False
    name: str = "pid"
    integral: NDArray = field(default_factory=lambda: np.zeros(2))

    def reset(self) -> None:
        self.integral = np.zeros(2)

    def prepare(self, ref) -> None:
        self.reset()

    def __call__(self, k, x, ref, dt) -> NDArray:
        e = ref.q[k] - x[:2]
        u = self.kp * e + self.ki * self.integral + self.kd * (ref.dq[k] - x[2:])
        self.integral = self.integral + e * dt
        if self.gravity_compensation:
            u = u + dynamics.gravity_torque(x[:2], self.params)
        return u


@dataclass
class ComputedTorque:
    """u = M(q)(q̈_d + K_D ė + K_P e) + C(q, q̇) q̇ + K q̇ + G(q)."""

    params: object
    omega: float = CT_BANDWIDTH
    name: str = "ct"

    def prepare(self, ref) -> None:
        pass

    def __call__(self, k, x, ref, dt) -> NDArray:
        kp, kd = self.omega**2, 2 * self.omega
        v = ref.ddq[k] + kd * (ref.dq[k] - x[2:]) + kp * (ref.q[k] - x[:2])
        return dynamics.inverse_dynamics(x[:2], x[2:], v, self.params)


@dataclass
class PDCTracking:
    """u = τ_d + G(q) − G(q_d) − Σ h_i(x) F_i (x − x_d).

    τ_d = inverse_dynamics(q_d, q̇_d, q̈_d) is the model feedforward of the
    reference; the PDC gains act on the tracking error, blended by the
    memberships at the measured state.
    """

    params: object
    gains: NDArray
    memberships: Callable[[NDArray], NDArray]
    name: str = "ts"

    def prepare(self, ref) -> None:
        # Feedforward minus the gravity at the reference, for every sample.
        self._ff = (dynamics.inverse_dynamics(ref.q, ref.dq, ref.ddq, self.params)
                    - dynamics.gravity_torque(ref.q, self.params))
        self._xd = ref.x
        r, m, n = self.gains.shape
        self._flat = self.gains.reshape(r, m * n)

    def __call__(self, k, x, ref, dt) -> NDArray:
        m, n = self.gains.shape[1:]
        K = (self.memberships(x) @ self._flat).reshape(m, n)
        return self._ff[k] + dynamics.gravity_torque(x[:2], self.params) - K @ (x - self._xd[k])


def tracking_design(params, alpha: float = TRACKING_ALPHA,
                    gain_bound: float = TRACKING_GAIN_BOUND):
    """Certified PDC design for the gravity-compensated arm.

    With u = G(q) + v the arm is x' = A₀(x) x + B(x) v, where A₀ is A with
    g = 0: the gravity premises vanish and only the rate premises carry
    uncertainty, so much smaller gains certify a decay rate.
    """
    from . import lmi
    return lmi.certified_design(params.replace(g=0.0), alpha=alpha, gain_bound=gain_bound)


def _unchecked_memberships(model):
    # The simulator flags region exits itself; memberships here must not raise.
    return lambda x: model.memberships_from_premises(model.premises(x))


def standard_controllers(params, design=None) -> dict[str, Callable[[], object]]:
    """Factories of the four compared controllers, keyed as in Table 4.

    "pid": the paper's gains, no gravity compensation; "ts": the certified
    tracking PDC; "ts_paper": the same law with the printed F1…F8 on the
    paper's 8-rule memberships; "ct": computed torque.
    """
    from . import tsmodel

    design = tracking_design(params) if design is None else design
    m8 = tsmodel.paper_reduced_model(params, tsmodel.PAPER_REGION, "paper")
    return {
        "pid": lambda: PID(params=params),
        "ts": lambda: PDCTracking(params, design.F, _unchecked_memberships(design.model)),
        "ts_paper": lambda: PDCTracking(params, paper.F_PRINTED, _unchecked_memberships(m8),
                                        name="ts_paper"),
        "ct": lambda: ComputedTorque(params),
    }
