"""The solar array over a year of a scenario's orbit: monthly means of the array's output in sunlight,
its cosine of incidence and the Sun's distance factor (issue 20).

    python benchmarks/array_year.py [--scenario leo] [--step-h 1]

The track is propagated once over 365.25 days on a ``--step-h`` grid (SGP4 + DE421, the engine's
own functions: :func:`mission.orbit.attitude.array_cosine`, :func:`~mission.orbit.attitude.sun_distance_factor`,
:func:`mission.power.solar_power_W`), and compared with the Earth's Keplerian orbit (e = 0.0167086).
"""

from __future__ import annotations

import argparse
import sys
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.orbit.attitude import array_cosine, body_axes, sun_distance_factor, sun_in_body  # noqa: E402
from mission.orbit.track import compute_track  # noqa: E402
from mission.power import solar_power_W  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="leo")
    ap.add_argument("--step-h", type=float, default=1.0)
    a = ap.parse_args()
    sc = load_scenario(ROOT / "scenarios" / f"{a.scenario}.yaml")
    tr = compute_track(sc.orbit, (), 365.25 * 86400.0, a.step_h * 3600.0)
    axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, sc.orbit.attitude)
    cos = array_cosine(sun_in_body(axes, tr.position_m, tr.sun_position_m), sc.power.array.pointing, sc.power.array.normal_body)
    d = sun_distance_factor(tr.position_m, tr.sun_position_m)
    out = solar_power_W(tr.sunlit_fraction, sc.power, cos, d)
    lit = tr.sunlit_fraction > 0.999
    start = datetime.fromisoformat(tr.start_utc.replace("Z", "+00:00"))
    months = np.array([(start + timedelta(seconds=float(t))).strftime("%Y-%m") for t in tr.t_s])
    p0 = sc.power.array_power_sunlit_W
    print(f"{a.scenario}: array {sc.power.array.pointing}, attitude {sc.orbit.attitude}; {p0:.1f} W at normal incidence and 1 AU")
    print(f"{'month':8s} {'array in sun [W]':>17s} {'vs year mean':>12s} {'cos':>6s} {'(1AU/r)^2':>10s} {'beta [deg]':>11s}")
    mean_lit = out[lit].mean()
    for m in dict.fromkeys(months):
        k = lit & (months == m)
        print(
            f"{m:8s} {out[k].mean():17.1f} {out[k].mean() / mean_lit - 1:+12.2%} {cos[k].mean():6.3f} "
            f"{d[k].mean():10.4f} {tr.beta_deg[months == m].mean():11.1f}"
        )
    e = 0.0167086
    print(
        f"(1 AU/r)^2 over the year: {d.min():.4f} .. {d.max():.4f} (Kepler, e = {e}: {1 / (1 + e) ** 2:.4f} .. "
        f"{1 / (1 - e) ** 2:.4f}); the array in sun: {out[lit].min():.1f} .. {out[lit].max():.1f} W, "
        f"{out[lit].max() / mean_lit - 1:+.2%} / {out[lit].min() / mean_lit - 1:+.2%} about its mean"
    )


if __name__ == "__main__":
    main()
