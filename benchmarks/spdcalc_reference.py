"""The independent reference of design/crystal_focused.md: spdcalc's fibre-coupled brightness against ours.

    pip install spdcalc-py==1.0.1 numpy        # in a separate environment: not a project dependency
    python benchmarks/spdcalc_reference.py --waists 100,70.71 [--from 5 --to 65 --step 0.2]
    PYTHONPATH=. python benchmarks/spdcalc_reference.py --ours --waists 100,70.71

spdcalc (kshalm/spdcalc, Rust core) gives the fibre-coupled phase-matching amplitude at (omega_s,
omega_i); with a CW pump omega_i = omega_p - omega_s, and |amplitude|^2 is integrated over omega_s
(1081 points, 1200-2188 nm) at each temperature. Peak from a parabola through the best three
points, FWHM from linear half-maximum crossings. spdcalc leaves out the poling period's thermal
expansion, so ``--ours`` runs our model with alpha = beta = 0 for the comparison.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

C = 299_792_458.0
YAML = """
crystal: {{kind: LiNb_MgO, pm_type: Type0_e_ee, phi_deg: 0.0, theta_deg: 90.0, length_um: 10000.0,
          temperature_c: {T}, counter_propagation: false}}
pump: {{wavelength_nm: 775.0, waist_um: {wp}, bandwidth_nm: 0.01, average_power_mw: 1.0, spectrum_threshold: 0.01}}
signal: {{wavelength_nm: 1550.0, phi_deg: 0.0, theta_deg: 0.0, waist_um: {ws}, waist_position_um: 0.0}}
idler: {{wavelength_nm: 1550.0, phi_deg: 180.0, theta_deg: 0.0, waist_um: {ws}, waist_position_um: 0.0}}
periodic_poling: {{poling_period_um: 19.388}}
deff_pm_per_volt: 1.0
"""


def spdcalc_brightness(T: float, ws: float, wp: float, n: int = 1081) -> float:
    import spdcalc

    s = spdcalc.SPDC.from_yaml(YAML.format(T=T, ws=ws, wp=wp))
    w0 = np.pi * C / 775e-9
    om = np.linspace(-(2 * np.pi * C / 1200e-9 - w0), 2 * np.pi * C / 1200e-9 - w0, n)
    integ = spdcalc.Integrator.gauss_legendre(200)
    vals = np.array([abs(spdcalc.phasematch_fiber_coupling(w0 + o, w0 - o, s, integ)) ** 2 for o in om])
    return float(np.trapezoid(vals, om))


def peak_fwhm(T: np.ndarray, B: np.ndarray) -> tuple[float, float]:
    k = int(np.argmax(B))
    y0, y1, y2 = B[k - 1 : k + 2]
    h = T[1] - T[0]
    shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    half = 0.5 * (y1 - 0.25 * (y0 - y2) * shift)
    i = k
    while i > 0 and B[i] > half:
        i -= 1
    j = k
    while j < len(B) - 1 and B[j] > half:
        j += 1
    if B[i] > half or B[j] > half:
        return float(T[k] + shift * h), float("nan")  # no half maximum inside the scan
    lo = T[i] + (half - B[i]) / (B[i + 1] - B[i]) * h
    hi = T[j - 1] + (half - B[j - 1]) / (B[j] - B[j - 1]) * h
    return float(T[k] + shift * h), float(hi - lo)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--waists", default="100,70.71", help="collection (signal = idler) and pump waists [um]")
    ap.add_argument("--from", dest="t0", type=float, default=5.0)
    ap.add_argument("--to", dest="t1", type=float, default=65.0)
    ap.add_argument("--step", type=float, default=0.2)
    ap.add_argument("--ours", action="store_true", help="our model (no poling expansion) instead of spdcalc")
    a = ap.parse_args()
    ws, wp = (float(v) for v in a.waists.split(","))
    T = np.arange(a.t0, a.t1, a.step)
    if a.ours:
        sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
        from mission.source.crystal import Crystal

        c = Crystal(alpha_per_K=0.0, beta_per_K2=0.0, pump_waist_um=wp, signal_waist_um=ws, idler_waist_um=ws)
        print(
            f"ours    ws={ws:g} wp={wp:g} xi={[round(x, 3) for x in c.focusing_parameters()]}: "
            f"peak {c.peak_brightness_temperature_C():.3f} C, FWHM {c.temperature_acceptance_K():.3f} K"
        )
        return
    B = np.array([spdcalc_brightness(t, ws, wp) for t in T])
    peak, fwhm = peak_fwhm(T, B)
    print(f"spdcalc ws={ws:g} wp={wp:g}: peak {peak:.3f} C, FWHM {fwhm:.3f} K")


if __name__ == "__main__":
    main()
