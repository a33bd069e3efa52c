"""Heat inputs of the thermal network as functions of time: sunlight, albedo and Earth IR.

The structure absorbs (Gilmore, *Spacecraft Thermal Control Handbook* vol. 1, 2nd ed.,
2002, ch. 2, orbital heat loads)

    Q_env(t) = alpha S A_sun f_sun(t) + alpha S a A_earth K(t) + eps E_IR A_earth F(t),

with ``f_sun`` the visible fraction of the solar disc, ``K`` the albedo view factor of the
visible sunlit cap and ``F`` the nadir view factor at the altitude
(:mod:`mission.thermal.earth_loads`). Albedo does not switch with the satellite's own shadow:
a satellite just inside the umbra still sees the sunlit crescent. The electrical dissipation
per node is not an environment load; the network takes it as explicit arguments.

:class:`EnvironmentLoads` holds these terms on the orbit's time grid and evaluates them at
any time by linear interpolation, so an integrator may take steps of any length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import ThermalConfig
from .earth_loads import nadir_view_factor

try:  # the compiled routine np.interp calls (the same numbers; ~3 us less per call)
    from numpy._core.multiarray import interp as _interp
except ImportError:  # pragma: no cover - another numpy layout
    _interp = np.interp

__all__ = ["EnvironmentLoads", "sun_tracking_terms_W", "SUN_TRACKING_VIEW_FACTOR"]

#: View factor of the sun-tracking approximation when the scenario leaves it to the altitude:
#: a nadir plate at 500 km (the default orbit), ``(R/(R+h))^2``.
SUN_TRACKING_VIEW_FACTOR = nadir_view_factor(500e3)


@dataclass(frozen=True, eq=False)
class EnvironmentLoads:
    """Sun, albedo and Earth IR absorbed by the structure on a time grid [W].

    Attributes:
        t_s: sample times [s], increasing.
        solar_W, albedo_W, earth_ir_W: the three absorbed loads at each sample [W].
    """

    t_s: np.ndarray
    solar_W: np.ndarray
    albedo_W: np.ndarray
    earth_ir_W: np.ndarray

    @classmethod
    def from_geometry(
        cls, t_s, sunlit_fraction, albedo_view_factor, earth_view_factor, cfg: ThermalConfig, sun_area_m2=None, earth_area_view_m2=None, distance_factor=1.0
    ) -> EnvironmentLoads:
        """The loads for an orbit's geometry.

        ``Q_sun = alpha S d A_sun(t) f_sun``, ``Q_albedo = alpha S d a K (sum_i A_i F_i) / F`` and
        ``Q_IR = eps E_IR sum_i A_i F_i``, with ``d = (1 AU / r)^2``, ``A_sun(t)`` the bare faces
        projected towards the Sun and ``F_i`` each face's view factor to the Earth (both from
        the attitude, :mod:`mission.orbit.attitude`). Each face's albedo is the nadir plate's
        ``K`` scaled by its ``F_i / F`` (exact for the nadir face; for a side face it
        ignores on which side of it the sunlit cap lies).

        Args:
            t_s: sample times [s].
            sunlit_fraction: visible fraction of the solar disc at each sample, in [0, 1].
            albedo_view_factor: ``K`` of a nadir plate at each sample
                (:func:`~mission.thermal.earth_loads.albedo_view_factor`).
            earth_view_factor: ``F`` of a nadir plate at each sample
                (:func:`~mission.thermal.earth_loads.nadir_view_factor`).
            cfg: the thermal section. A fixed ``environment.earth_view_factor`` replaces ``F``
                and scales ``K`` by the same ratio (the attitude's share of the Earth seen).
            sun_area_m2: bare area projected towards the Sun at each sample [m^2]
                (:func:`~mission.orbit.attitude.projected_areas_m2`); default: the structure's
                orbit-mean ``sun_facing_area_m2``.
            earth_area_view_m2: ``sum_i A_i F_i`` at each sample [m^2]; default:
                ``earth_facing_area_m2 x F``.
            distance_factor: ``(1 AU / r)^2`` at each sample (scalar or array).
        """
        st, env = cfg.structure, cfg.environment
        t = np.asarray(t_s, dtype=float)
        f_sun = np.broadcast_to(np.asarray(sunlit_fraction, dtype=float), t.shape)
        k = np.broadcast_to(np.asarray(albedo_view_factor, dtype=float), t.shape)
        f = np.broadcast_to(np.asarray(earth_view_factor, dtype=float), t.shape)
        d = np.broadcast_to(np.asarray(distance_factor, dtype=float), t.shape)
        a_view = st.earth_facing_area_m2 * f if earth_area_view_m2 is None else np.broadcast_to(np.asarray(earth_area_view_m2, dtype=float), t.shape)
        # The albedo per unit sum_i A_i F_i is K / F of the nadir plate, a ratio of the orbit's own geometry
        # (F > 0 at any altitude). A fixed environment.earth_view_factor scales K and F alike, so the ratio
        # stays (K and F below are the orbit's), and only sum_i A_i F_i scales: F = 0 (no Earth in view)
        # gives no albedo and no IR, not 0/0.
        if env.earth_view_factor is not None:  # a fixed F for a nadir plate: the faces scale with it
            a_view = a_view * (env.earth_view_factor / f)
        a_sun = np.full(t.shape, st.sun_facing_area_m2) if sun_area_m2 is None else np.broadcast_to(np.asarray(sun_area_m2, dtype=float), t.shape)
        sun_W = st.absorptivity * env.solar_constant_W_per_m2 * d
        return cls(t, sun_W * a_sun * f_sun, sun_W * env.albedo_fraction * a_view * k / f, st.emissivity * env.earth_ir_W_per_m2 * a_view)

    def absorbed_W(self, t_s):
        """Total absorbed load at time(s) ``t_s`` [W] (linear between samples, held outside)."""
        total = self.__dict__.get("_total")
        if total is None:
            total = self.solar_W + self.albedo_W + self.earth_ir_W
            object.__setattr__(self, "_total", total)
        if isinstance(t_s, float):  # the engine's hot path: numpy's own interpolation, without its checks
            return float(_interp(t_s, self.t_s, total, None, None))
        out = np.interp(t_s, self.t_s, total)
        return float(out) if np.ndim(out) == 0 else out

    def mean_W(self) -> dict[str, float]:
        """Time means over the grid (trapezoid) of each load [W]."""
        span = self.t_s[-1] - self.t_s[0]
        return {k: float(np.trapezoid(getattr(self, k), self.t_s) / span) for k in ("solar_W", "albedo_W", "earth_ir_W")}


def sun_tracking_terms_W(cfg: ThermalConfig) -> tuple[float, float]:
    """``(per unit sunlit fraction, always on)`` environment loads of the sun-tracking
    approximation [W] (no dissipation)."""
    st, env = cfg.structure, cfg.environment
    f = SUN_TRACKING_VIEW_FACTOR if env.earth_view_factor is None else env.earth_view_factor
    solar_W = st.absorptivity * env.solar_constant_W_per_m2 * st.sun_facing_area_m2
    # Albedo is sunlight reflected by Earth: same absorptivity, same on/off as the sun.
    albedo_W = st.absorptivity * env.solar_constant_W_per_m2 * env.albedo_fraction * f * st.earth_facing_area_m2
    # Kirchhoff: a grey surface absorbs IR with its IR emissivity.
    earth_ir_W = st.emissivity * env.earth_ir_W_per_m2 * f * st.earth_facing_area_m2
    return solar_W + albedo_W, earth_ir_W
