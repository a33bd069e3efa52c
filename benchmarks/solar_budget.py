"""One day of a scenario's solar budget: the array under each pointing, and the structure's absorbed loads
from the box, the attitude and the Sun's distance (issue 20).

    python benchmarks/solar_budget.py [--scenarios dawn_dusk,leo,iss_like]

The same functions the engine calls (orbit_data, mission.orbit.attitude, power.solar_power_W,
thermal.loads.EnvironmentLoads), over 15 orbits.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.engine import orbit_for  # noqa: E402
from mission.engine.satellite import structure_areas_m2  # noqa: E402
from mission.orbit.attitude import array_cosine  # noqa: E402
from mission.power import solar_power_W  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402
from mission.thermal.loads import EnvironmentLoads  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenarios", default="dawn_dusk,leo,iss_like")
    for name in ap.parse_args().scenarios.split(","):
        sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        o = orbit_for(sc, 15)
        lit = o.sunlit_fraction > 0.5
        print(
            f"{name}: beta {o.beta_deg.mean():.1f} deg, (1 AU/r)^2 {o.sun_distance_factor.mean():.4f}, "
            f"sunlit {o.sunlit_fraction.mean():.3f}; stated array: {sc.power.array.pointing} {sc.power.array.normal_body}"
        )
        for pointing, normal in (("two_axis", (0, 0, -1)), ("one_axis", (0, 0, -1)), ("fixed", (0, 1, 0)), ("fixed", (0, -1, 0)), ("fixed", (0, 0, -1))):
            cos = array_cosine(o.sun_body, pointing, normal)
            gen = solar_power_W(o.sunlit_fraction, sc.power, cos, o.sun_distance_factor)
            print(
                f"   array {pointing:8s} {str(normal if pointing == 'fixed' else ''):12s} mean cos {cos[lit].mean():.3f}  "
                f"in sunlight {gen[lit].mean():6.1f} W  orbit mean {gen.mean():6.1f} W"
            )
        sun, earth = structure_areas_m2(sc.thermal.structure, o)
        loads = EnvironmentLoads.from_geometry(
            o.t_s,
            o.sunlit_fraction,
            o.albedo_view_factor,
            o.earth_view_factor,
            sc.thermal,
            sun_area_m2=sun,
            earth_area_view_m2=earth,
            distance_factor=o.sun_distance_factor,
        )
        means = loads.mean_W()
        print(
            f"   structure: bare area towards the Sun {sun[lit].mean():.3f} m^2 (in sunlight), sum A_i F_i "
            f"{earth.mean():.3f} m^2; absorbed Sun {means['solar_W']:.1f} W, albedo {means['albedo_W']:.1f} W, "
            f"Earth IR {means['earth_ir_W']:.1f} W (orbit means)"
        )


if __name__ == "__main__":
    main()
