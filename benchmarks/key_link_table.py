"""Link loss vs elevation and range for a scenario's downlink: one arm per station, Markdown rows.

    python benchmarks/key_link_table.py [--scenario scenarios/micius_dual.yaml] [--altitude-km 500]

The range is a spherical Earth's (radius 6371 km + the station's height) to a circular orbit of
``--altitude-km``: ``R = sqrt((Re + h)^2 - (Re cos el)^2) - Re sin el``. Three columns of loss per
station: the scenario's link as it flies, the same telescopes at Micius's 810 nm, and at 810 nm
with a 10 urad full-angle (1/e^2) divergence instead of the diffraction-limited beam (a beam
Micius-like in width, larger than the aperture's optimum).
"""

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.link.downlink import downlink_arm, link_wavelength_nm, loss_dB  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402

RE_KM = 6371.0


def range_km(elevation_deg: np.ndarray, altitude_km: float, station_km: float) -> np.ndarray:
    r0 = RE_KM + station_km
    e = np.radians(elevation_deg)
    return np.sqrt((RE_KM + altitude_km) ** 2 - (r0 * np.cos(e)) ** 2) - r0 * np.sin(e)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "micius_dual.yaml"))
    ap.add_argument("--altitude-km", type=float, default=500.0)
    a = ap.parse_args()
    sc = load_scenario(a.scenario)
    link = sc.link
    lam = link_wavelength_nm(link, sc.source.pump.wavelength_nm)
    wide_waist = 810e-9 / (np.pi * 5e-6)  # theta_half = lambda / (pi w0) = 5 urad
    wide = dataclasses.replace(link, transmitter=dataclasses.replace(link.transmitter, waist_m=wide_waist))
    el = np.array([10.0, 15.0, 20.0, 30.0, 45.0, 60.0, 90.0])
    night = np.full_like(el, -30.0)
    print(f"| station | elevation | range | loss at {lam:g} nm (scenario) | at 810 nm | at 810 nm, 10 urad beam |")
    print("|---|---|---|---|---|---|")
    for st in sc.stations:
        rng = range_km(el, a.altitude_km, st.altitude_m / 1e3)
        cols = [
            loss_dB(downlink_arm(lk, st.name, st.altitude_m, lm, rng * 1e3, el, night).efficiency) for lk, lm in ((link, lam), (link, 810.0), (wide, 810.0))
        ]
        for i, e in enumerate(el):
            print(f"| {st.name} | {e:g}° | {rng[i]:.0f} km | {cols[0][i]:.1f} dB | {cols[1][i]:.1f} dB | {cols[2][i]:.1f} dB |")


if __name__ == "__main__":
    main()
