"""The crystal-oven heater: a PI controller with saturation and anti-windup.

The heater can only heat: its power lies in ``[0, min(max_power_W, available_W)]``, where
``available_W`` is what the power system grants. When the command saturates (a cold
eclipse, or the power system denies the heater) the crystal drifts off its set point, and
with it the phase matching and the source's brightness: that drift is the physics the
mission needs from this module.

Control law (the textbook parallel PI, Astrom & Murray, *Feedback Systems* 2008, ch. 10):

    P = Kp e + I,    dI/dt = Ki e,    e = T_set - T_oven,

with conditional integration as anti-windup (Astrom & Murray sec. 10.4: the integral is
frozen while the output is saturated), so that the controller recovers at once when the
heater comes back instead of overshooting by the integral it piled up in eclipse.

The mission solves the implicit form (:class:`~mission.thermal.network.ThermalNetwork`): the
command is evaluated at the *end* of the step (``P = I + (Kp + Ki dt) e'``), together with the
node temperatures, which is backward Euler applied to plant and controller at once. It is
unconditionally stable and models a controller much faster than the 30-s mission step (real
oven controllers run at 1-10 Hz), which is the case in flight. A sampled controller that reads
the temperature at the start of a step and holds its output (zero-order hold,
``settle(T_set - T, dt, limit)``) would be stable on a first-order oven of heat capacity ``C``
and leak ``G`` only while ``dt_s < 2 C / (G + Kp)`` (the closed-loop pole ``1 - dt (G + Kp) / C``
leaves the unit circle beyond it): about 29 s for the default 30-J/K oven and 2-W/K gain, too
close to the mission step (the tests show both).
"""

from __future__ import annotations

import math

from .config import OvenConfig

__all__ = ["OvenHeater", "heater_limit_W"]


def heater_limit_W(max_power_W: float, available_W: float | None = None) -> float:
    """The most the heater may draw now: its rating, capped by what the power system grants.

    Args:
        max_power_W: the heater's rating [W].
        available_W: power granted by the power system [W]; ``None`` for no cap. Negative
            grants count as zero.
    """
    if available_W is None or math.isnan(available_W):
        return max_power_W
    return min(max_power_W, max(0.0, available_W))


class OvenHeater:
    """PI controller of the crystal-oven heater, with saturation and anti-windup.

    Args:
        cfg: the oven section (set point, heater rating, gains).
        integral_W: initial integral term [W]; the steady-state heater power is the natural
            choice (it starts the loop without a transient).

    Attributes:
        integral_W: the integral term [W], kept within ``[0, max_power_W]``.
    """

    def __init__(self, cfg: OvenConfig, integral_W: float = 0.0):
        self.cfg = cfg
        self.setpoint_C = cfg.setpoint_C
        self.max_power_W = cfg.max_power_W
        self.kp_W_per_K = cfg.proportional_gain_W_per_K
        self.ki_W_per_K_s = cfg.integral_gain_W_per_K_s
        self.integral_W = self._clamp_integral(integral_W)

    def _clamp_integral(self, integral_W: float) -> float:
        return min(self.max_power_W, max(0.0, float(integral_W)))

    def implicit_gain_W_per_K(self, dt_s: float) -> float:
        """Slope of the unsaturated command against the end-of-step error, ``Kp + Ki dt`` [W/K]."""
        return self.kp_W_per_K + self.ki_W_per_K_s * dt_s

    def settle(self, error_K: float, dt_s: float, limit_W: float) -> float:
        """Apply the PI law to an error, saturate it, and integrate only if unsaturated.

        Args:
            error_K: set point minus oven temperature [K].
            dt_s: the step over which the error is integrated [s].
            limit_W: the ceiling for this step, from :func:`heater_limit_W` [W].

        Returns:
            The heater power [W].
        """
        wanted_W = self.law_W(error_K, dt_s)
        if wanted_W > limit_W:
            return limit_W
        if wanted_W < 0.0:
            return 0.0
        self.integral_W = self._clamp_integral(self.integral_W + self.ki_W_per_K_s * dt_s * error_K)
        return wanted_W

    def law_W(self, error_K: float, dt_s: float) -> float:
        """The PI law before saturation, ``I + (Kp + Ki dt) e`` with ``e`` the end-of-step error [W].

        The one home of the control law: :meth:`settle` saturates it, and the thermal network's
        linearly implicit step solves the oven row with it (:meth:`implicit_gain_W_per_K`).
        """
        return self.integral_W + self.implicit_gain_W_per_K(dt_s) * error_K
