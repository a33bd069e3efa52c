"""The oracle: a lower bound on the time to align, and a controller that nearly attains it.

**The bound** (:func:`alignment_bound`, what the benchmark reports as ``oracle``). On a fixed
bench, any controller is scored aligned at the end of a reading whose *measured* rate reaches
``target = success_fraction * c_max`` (the referee of :mod:`mission.controllers.drive`: a
reading of fewer than ``N = success_min_counts`` counts is confirmed by a further ``N / target``
seconds). Its time is at least

    t_bound = T_move(start -> nearest point of R) + N / (c_max (1 + k / sqrt(N)))

* ``R`` is the set of positions where an accepted reading is not vanishingly unlikely: mean
  registered rate ``m(p) >= target (1 - k / sqrt(N))``. Every accepted reading holds at
  least ``N`` counts at its rate or is confirmed by ``N`` counts' worth of time, so the
  relative error of the rate it is judged on is at most ``1 / sqrt(N)``: outside ``R`` an
  acceptance is a ``k``-sigma fluctuation (``k = 5``: 2.9e-7 per reading; Poisson counts
  near the normal limit, N >= 10^4). ``k = 0`` gives the bare rule ``m(p) >= target``.
* The rule is on the *measured* rate, and the detector's dead time compresses it
  (non-paralysable, ``m = R / (1 + R tau)``, Knoll eq. 4.26): on the leo bench 90 % of
  ``c_max`` is reached at a true coupling of 0.8875 of the peak, not 0.90.
* ``T_move``: the stage moves its axes together, so a move costs the largest axis travel
  over the speed plus the settling time (:meth:`mission.source.bench.Stage.travel_time_s`);
  no path of several moves is shorter. The nearest point of ``R`` in that (Chebyshev)
  distance is found exactly: at each lens separation ``R`` is a disc (the overlap of two
  Gaussian modes is ``A(z) exp(-c(z) r^2)``, Joyce & DeLoach 1984), whose Chebyshev
  distance has a closed form, minimised over ``z``. Travel limits are ignored (that can only
  lower the bound).
* The reading: ``N`` counts take at least ``N / c_max`` seconds at the peak, less a
  ``k``-sigma Gamma fluctuation; a shorter reading costs the referee's ``N / target``.

**The controller** (:class:`Oracle`). In the mission there is no fixed bench to bound (the
optimum drifts while the window runs), so there the oracle *runs*: it moves straight to the
true optimum and counts once, long enough for the referee. On a fixed bench that is slower
than the bound by the extra travel from the region's edge to the optimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..source.bench import Bench, cartesian
from .base import AlignTask, Controller, Measure, MoveTo

__all__ = ["Bound", "Oracle", "alignment_bound", "success_coupling"]


@dataclass(frozen=True)
class Bound:
    """The lower bound of one trial (see the module doc).

    Attributes:
        time_s: the bound, ``move_s + read_s`` [s].
        move_s: the shortest move into the region ``R`` [s] (0 if the start is in it).
        read_s: the shortest reading the referee accepts [s].
        position: the nearest point of ``R`` ``(r, theta, z)`` [um, rad, um].
        distance_um: its distance from the start, the largest axis travel [um].
        coupling: the true coupling there, as a share of the peak coupling.
        threshold_coupling: the share of the peak coupling that bounds ``R``.
    """

    time_s: float
    move_s: float
    read_s: float
    position: tuple[float, float, float]
    distance_um: float
    coupling: float
    threshold_coupling: float


def success_coupling(bench: Bench, task: AlignTask, sigma: float = 0.0) -> float:
    """The coupling, as a share of the peak, at which the mean *registered* rate reaches the target.

    ``sigma`` lowers the target by ``sigma / sqrt(success_min_counts)`` (the region where an
    accepted reading is at most a ``sigma``-sigma fluctuation). Inverts the detector's rate
    (dead time included); 0 if even no signal reaches it.
    """
    need = task.success_min_counts
    margin = min(1.0, sigma / math.sqrt(need)) if need > 0 else 1.0 if sigma > 0 else 0.0
    target = task.target_rate_hz * (1.0 - margin)
    peak = bench.source_rate_hz * bench.coupling.peak_efficiency

    def excess(share: float) -> float:
        return float(bench.detector.rate(peak * share)) - target

    if excess(0.0) >= 0:
        return 0.0
    if excess(1.0) < 0:
        return math.inf  # the target is out of reach
    return float(brentq(excess, 0.0, 1.0, xtol=1e-12))


def _lateral_chebyshev(ux, uy, radius):
    """Smallest ``d`` with the square ``[-d, d]^2`` reaching the disc of ``radius`` around ``(ux, uy)``."""
    a = np.maximum(np.abs(ux), np.abs(uy))
    b = np.minimum(np.abs(ux), np.abs(uy))
    # Corner case (d <= b): (a - d)^2 + (b - d)^2 = radius^2; edge case (d >= b): a - d = radius.
    disc = np.maximum((a + b) ** 2 - 2 * (a**2 + b**2 - radius**2), 0.0)
    corner = 0.5 * ((a + b) - np.sqrt(disc))
    d = np.where(corner <= b, corner, a - radius)
    return np.where(np.hypot(a, b) <= radius, 0.0, np.maximum(d, 0.0))


def alignment_bound(bench: Bench, task: AlignTask, sigma: float = 5.0) -> Bound:
    """The shortest time any controller could need to be scored aligned on ``bench`` (module doc).

    Args:
        bench: the bench, its stage at the start position and its optimum where it is.
        task: the success rule (fraction, referee counts) and the stage.
        sigma: how unlikely an acceptance outside the region must be, in standard deviations.
    """
    coupling, eta_peak = bench.coupling, bench.coupling.peak_efficiency
    share = success_coupling(bench, task, sigma)
    need = task.success_min_counts
    read_s = need / (task.max_rate_hz * (1.0 + sigma / math.sqrt(need))) if need > 0 else 0.0
    if not math.isfinite(share):
        return Bound(math.inf, math.inf, read_s, bench.position, math.inf, 0.0, share)
    r0, th0, z0 = bench.position
    x0, y0 = cartesian(r0, th0)
    dx, dy, dz = bench.optimum_offset_um
    ux, uy = dx - x0, dy - y0
    thr = share * eta_peak
    zopt = coupling.optimum_z_um

    def radius(z_optics):
        """The lateral radius of R at lens separation z (as the optics see it) [um]; -1 outside R."""
        amp = np.asarray(coupling.efficiency(0.0, 0.0, z_optics), dtype=float)
        c = -np.log(np.asarray(coupling.efficiency(1.0, 0.0, z_optics), dtype=float) / amp)  # [1/um^2]
        with np.errstate(divide="ignore"):
            return np.where(amp >= thr, np.sqrt(np.log(np.maximum(amp, thr) / thr) / c), -1.0)

    # The on-axis coupling falls symmetrically on either side of Z0 (it depends on |z - Z0|).
    span = 1.0
    while float(coupling.efficiency(0.0, 0.0, zopt + span)) >= thr and span < 1e6:
        span *= 2
    half = brentq(lambda u: float(coupling.efficiency(0.0, 0.0, zopt + u)) - thr, 0.0, span, xtol=1e-9) if thr > 0 and span < 1e6 else span

    def distance(z_stage):
        rho = radius(np.asarray(z_stage, dtype=float) - dz)
        d = np.maximum(np.abs(np.asarray(z_stage) - z0), _lateral_chebyshev(ux, uy, np.maximum(rho, 0.0)))
        return np.where(rho >= 0, d, np.inf)

    grid = np.linspace(zopt + dz - half, zopt + dz + half, 4001)
    dist = distance(grid)
    i = int(np.argmin(dist))
    res = minimize_scalar(
        lambda z: float(distance(z)), bounds=(grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]), method="bounded", options={"xatol": 1e-7}
    )
    candidates = [(float(res.fun), float(res.x)), (float(dist[i]), float(grid[i])), (float(distance(z0)), float(z0))]
    d_best, z_best = min(candidates)  # the start's own z is a candidate: a start inside R needs no move
    move_s = 0.0 if d_best <= 0.0 else d_best / task.stage.speed_um_per_s + task.stage.settle_s
    # The point reached: the point of the travel square nearest the disc's centre.
    px, py = x0 + float(np.clip(ux, -d_best, d_best)), y0 + float(np.clip(uy, -d_best, d_best))
    point = (float(np.hypot(px, py)), float(np.arctan2(py, px)), z_best)
    eta = float(bench.efficiency(point)) / eta_peak
    return Bound(move_s + read_s, move_s, read_s, point, d_best, eta, share)


class Oracle(Controller):
    """Knows the optimum. On a fixed bench its result is :func:`alignment_bound`; in the mission it runs.

    ``run``: move straight to the true optimum, count there long enough for the referee
    (``verify_counts``, at least the task's ``success_min_counts``, at the target rate), and
    again if that reading fell short.

    Args:
        verify_counts: counts the reading must expect at the target rate (default 100).
        sigma: the bound's margin against lucky readings (see :func:`alignment_bound`).
    """

    name = "oracle"
    reads_truth = True

    def __init__(self, verify_counts: int = 100, sigma: float = 5.0):
        self.verify_counts = verify_counts
        self.sigma = sigma

    def bound_trial(self, bench: Bench, task: AlignTask):
        """The benchmark's oracle row: the lower bound as a :class:`~mission.controllers.drive.TrialResult`."""
        from .drive import TrialResult

        b = alignment_bound(bench, task, self.sigma)
        aligned = b.time_s <= task.time_limit_s
        bench.position = bench.stage.clip(*b.position)
        return TrialResult(
            aligned=aligned,
            time_to_align_s=b.time_s if aligned else None,
            elapsed_s=min(b.time_s, task.time_limit_s),
            measurements=1,
            moves=int(b.move_s > 0),
            measure_s=b.read_s,
            move_s=b.move_s,
            final_efficiency=float(bench.efficiency()),
        )

    def run(self, task: AlignTask, rng: np.random.Generator):
        if task.truth is None:
            raise ValueError("the oracle needs task.truth (the optimum); only the benchmark and the mission provide it")
        gate = max(self.verify_counts, task.success_min_counts) / max(task.target_rate_hz, 1e-9)
        while True:
            yield MoveTo(*task.truth)
            yield Measure(gate)
