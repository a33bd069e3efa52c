"""Albedo and Earth IR by geometry against the old sun-tracking albedo, per shipped scenario.

    python benchmarks/earth_loads.py [--orbits 15]

For each scenario: the orbit-mean albedo absorbed by the structure (sun-tracking: full albedo
whenever the satellite is sunlit, F = 0.86; geometric: the visible sunlit cap; the cosine
approximation F cos(zeta_ss)), the Earth IR, and the bench and structure temperatures of the
thermal network run alone on each load (heater under PI control, config dissipations), so
the albedo's effect is seen without the power system. The figures of design/earth_loads.md.
"""

import argparse
from pathlib import Path

import numpy as np

from mission.engine import orbit_for
from mission.orbit.track import compute_track
from mission.scenario import load_scenario
from mission.thermal import EnvironmentLoads, ThermalNetwork
from mission.thermal.earth_loads import albedo_view_factor_cosine
from mission.thermal.loads import sun_tracking_terms_W

SCENARIOS = ["leo", "dawn_dusk", "iss_like", "power_starved", "vibration_heavy"]


def _range(y: np.ndarray) -> str:
    return f"{y.min():.1f}-{y.max():.1f}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--orbits", type=float, default=15)
    a = ap.parse_args()
    cols = [
        "scenario",
        "alt km",
        "F",
        "albedo old W",
        "albedo geo W",
        "albedo cos W",
        "old/geo",
        "IR old W",
        "IR geo W",
        "bench old C",
        "bench geo C",
        "structure old C",
        "structure geo C",
    ]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for name in SCENARIOS:
        sc = load_scenario(Path("scenarios") / f"{name}.yaml")
        orbit = orbit_for(sc, a.orbits)
        cfg = sc.thermal
        loads = EnvironmentLoads.from_geometry(orbit.t_s, orbit.sunlit_fraction, orbit.albedo_view_factor, orbit.earth_view_factor, cfg)
        st, env = cfg.structure, cfg.environment
        per_sun_W, ir_old_W = sun_tracking_terms_W(cfg)
        old_alb = per_sun_W - st.absorptivity * env.solar_constant_W_per_m2 * st.sun_facing_area_m2
        span = orbit.t_s[-1] - orbit.t_s[0]
        old_alb_W = old_alb * float(np.trapezoid(orbit.sunlit_fraction, orbit.t_s) / span)
        geo = loads.mean_W()
        track = compute_track(sc.orbit, (), span, sc.mission.step_s)
        cos_K = albedo_view_factor_cosine(track.position_m, track.sun_position_m)
        cos_W = st.absorptivity * env.solar_constant_W_per_m2 * env.albedo_fraction * st.earth_facing_area_m2 * float(np.trapezoid(cos_K, track.t_s) / span)
        old = ThermalNetwork(cfg).simulate(orbit.t_s, orbit.sunlit_fraction)
        new = ThermalNetwork(cfg).simulate(orbit.t_s, absorbed_W=loads.absorbed_W(orbit.t_s))
        last = orbit.t_s >= orbit.t_s[-1] - orbit.period_s  # the last orbit: near periodic
        alt_km = (np.mean(1 / np.sqrt(orbit.earth_view_factor)) - 1) * 6371.0088
        row = [
            name,
            f"{alt_km:.0f}",
            f"{np.mean(orbit.earth_view_factor):.3f}",
            f"{old_alb_W:.1f}",
            f"{geo['albedo_W']:.1f}",
            f"{cos_W:.1f}",
            f"{old_alb_W / geo['albedo_W']:.2f}",
            f"{ir_old_W:.1f}",
            f"{geo['earth_ir_W']:.1f}",
            *(_range(run[k][last]) for k in ("bench_C", "structure_C") for run in (old, new)),
        ]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
