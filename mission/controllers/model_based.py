"""A model-based alignment controller: a maximum-likelihood fit of the Gaussian coupling peak.

The controller knows the *shape* of the coupling peak from the optics (the two free-space
waists and the wavelength, :mod:`mission.source.coupling`) and the detector (dead time), the
theoretical maximum rate ``c_max`` and the noise rate from the task, but not *where* the
peak is. Every count it takes goes into one Poisson likelihood of the peak position
``p_opt = (x0, y0, z0)`` and an amplitude scale; it probes where that likelihood learns the
most (on the flanks of the current estimate, not on the top), moves to the estimate and
checks it. Design notes, numbers and measured results: ``design/model_based.md``.

Model of the mean registered count at probe ``p`` with gate ``S`` [s]::

    mu = S * g(P e^s eta(p - p_opt) + n),   g(R) = R / (1 + R tau)

* ``eta = amp(d) / amp(0) * exp(-kappa(d) r^2)``, ``d`` the axial and ``r`` the lateral offset:
  the overlap of two Gaussian modes (Joyce & DeLoach, Appl. Opt. 23, 4187 (1984); the
  complex-beam-parameter form of :func:`mission.source.coupling.mode_overlap`), normalised
  to 1 at the peak. For matched waists ``w``: ``amp = 1 / (1 + (d / 2 z_R)^2)``,
  ``kappa(0) = 1 / w^2``.
* ``g``: the non-paralysable dead time (Knoll, *Radiation Detection and Measurement*, 4th
  ed., eq. 4.26); ``n = g^-1(noise_rate_hz)`` and ``P = g^-1(c_max) - n`` follow from the
  task, ``s`` (log amplitude scale, prior N(0, sigma_s^2)) lets the fit refine ``A``.
* Poisson log-likelihood ``sum N log mu - mu`` (exact also for count-until gates: the
  likelihood of a Gamma stopping time has the same form), plus Gaussian priors on ``p_opt``
  around the nominal optimum ``(0, 0, Z0)``; maximised from several starts by projected Fisher
  scoring (:func:`projected_scoring`: Newton steps with the expected Hessian, the Fisher
  information plus the prior's precision, inside the bounds), which needs a few likelihood
  passes where SLSQP's set-up cost more than the likelihood (issue 14).
* Fisher information of one probe: ``F = grad(mu) grad(mu)^T / mu`` (Poisson); the design
  radius maximises the radial information ``(dmu/dr)^2 / mu``, at ``r ~ w`` = the coupling's
  1/e^2 radius / sqrt(2) (S. M. Kay, *Fundamentals of Statistical Signal Processing:
  Estimation Theory*, 1993, sec. 3.9).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..source.bench import cartesian, cylindrical
from ..source.config import BenchConfig, SourceConfig
from ..source.model import SourceModel
from .base import AlignTask, Controller, Measure, MoveTo
from .config import ModelBasedConfig

#: Rounds of failed checks at a settled lateral estimate after which z is probed although the
#: fit predicts the target there (see ModelBasedController.run).
_DISBELIEF_ROUNDS = 2
#: Axial rounds without success after which the fit forgets what it has seen and starts afresh
#: where it is: the peak has moved under it (a knock during the attempt).
_RESTART_AXIAL_ROUNDS = 5
#: Readings kept at such a restart (the last round's).
_RESTART_KEEP = 3
#: The fit uses the latest this many readings (a successful episode takes ~5; a stalled one thousands).
_FIT_WINDOW = 400
#: Up to this many readings the likelihood is summed in plain floats (faster than numpy calls).
_FEW_POINTS = 16

__all__ = ["Design", "ModelBasedConfig", "ModelBasedController", "PeakModel", "projected_scoring", "spiral_points"]


class Design:
    """Probe points ``(n, 3)`` [um] prepared for many likelihood evaluations: their distinct z values.

    Attributes:
        points: the points as a float array (n, 3).
        z_unique: the distinct z values, sorted [um].
        z_index: for each point, the index of its z in ``z_unique``.
    """

    __slots__ = ("points", "z_unique", "z_index", "point_list", "z_list", "index_list")

    def __init__(self, points):
        self.points = np.atleast_2d(np.asarray(points, dtype=float))
        self.z_unique, self.z_index = np.unique(self.points[:, 2], return_inverse=True)
        self.point_list, self.z_list = self.points.tolist(), self.z_unique.tolist()  # for the plain-float path
        self.index_list = self.z_index.tolist()


def projected_scoring(fun, u0: np.ndarray, lo: np.ndarray, hi: np.ndarray, max_iter: int = 100, tol: float = 1e-6) -> tuple[np.ndarray, float]:
    """Minimise ``fun`` in the box ``[lo, hi]`` by projected Fisher scoring; returns ``(u, fun(u))``.

    ``fun(u)`` returns ``(value, gradient, H)`` with ``H`` positive definite (here: the expected
    Fisher information plus the prior's precision, the Hessian's expectation). Each iteration
    takes the Newton step ``-H^-1 g`` on the variables not held at a bound by their gradient
    (projected Newton: Bertsekas, SIAM J. Control Optim. 20, 221 (1982)), projects it onto the
    box and halves it until the value drops by Armijo's rule. It stops when the Newton decrement
    ``g^T H^-1 g / 2`` (the decrease the quadratic model predicts, in the value's own units: here
    log-likelihood, whose size grows with the counts while its resolution does not) is below
    ``tol``, or no step helps.
    Each iteration is one likelihood pass (more when it backtracks): a median of 10 passes per
    start on vibration_heavy, a few times cheaper than a general-purpose SLSQP call, whose
    set-up costs more than the likelihood; on a ridge where the expected and the observed
    Hessian differ it converges only linearly (up to a few hundred passes).
    """
    u = np.clip(np.asarray(u0, dtype=float), lo, hi)
    f, g, h = fun(u)
    for _ in range(max_iter):
        held = ((u <= lo) & (g > 0)) | ((u >= hi) & (g < 0))
        free = ~held
        if not free.any():
            break
        step = np.zeros_like(u)
        try:
            step[free] = -np.linalg.solve(h if free.all() else h[np.ix_(free, free)], g[free])
        except np.linalg.LinAlgError:
            step[free] = -g[free]
        if -0.5 * float(g[free] @ step[free]) < tol:
            break
        t, accepted = 1.0, False
        while t > 1e-12:
            un = np.clip(u + t * step, lo, hi)
            fn, gn, hn = fun(un)
            if np.isfinite(fn) and fn <= f + 1e-4 * float(g @ (un - u)):
                accepted = True
                break
            t *= 0.5
        if not accepted:
            break
        u, f, g, h = un, fn, gn, hn
    return u, float(f)


@dataclass(frozen=True)
class PeakModel:
    """The mean registered count rate around a coupling peak at an unknown position.

    Attributes:
        waist1_um, waist2_um: the free-space waists of the two focusers [um].
        wavelength_um: the wavelength in the medium [um].
        dead_time_s: the detector's non-paralysable dead time [s].
        signal_hz: ``P``, photon-detection rate at the peak before dead time [1/s].
        noise_hz: ``n``, dark + background rate before dead time [1/s].
    """

    waist1_um: float
    waist2_um: float
    wavelength_um: float
    dead_time_s: float
    signal_hz: float
    noise_hz: float

    @classmethod
    def for_task(cls, waists_um, wavelength_um: float, dead_time_s: float, task: AlignTask) -> PeakModel:
        """Invert the dead time on the task's rates: ``n = g^-1(noise)``, ``P = g^-1(c_max) - n``."""
        inv = lambda m: m / max(1.0 - m * dead_time_s, 1e-6)  # noqa: E731
        n = inv(task.noise_rate_hz)
        return cls(float(waists_um[0]), float(waists_um[1]), float(wavelength_um), float(dead_time_s), max(inv(task.max_rate_hz) - n, 1e-9), n)

    def _amp_kappa(self, d):
        """``amp(d) / amp(0)`` and ``kappa(d)`` of the mode overlap (module docstring) [-, 1/um^2]."""
        k = 2 * np.pi / self.wavelength_um
        z1 = np.pi * self.waist1_um**2 / self.wavelength_um
        beta = k / (2 * np.pi * self.waist2_um**2 / self.wavelength_um)
        den = d * d + z1 * z1
        re, im = 0.5 * k * z1 / den, 0.5 * k * d / den
        s2 = (re + beta) ** 2 + im**2
        amp0 = 4 * (0.5 * k / z1) * beta / (0.5 * k / z1 + beta) ** 2
        return 4 * re * beta / s2 / amp0, 2 * beta * (re * re + im * im + beta * re) / s2

    def eta(self, dx, dy, dz):
        """Relative coupling (1 at the peak) at offset ``(dx, dy, dz)`` from it [um]."""
        amp, kap = self._amp_kappa(np.asarray(dz, dtype=float))
        return amp * np.exp(-kap * (np.asarray(dx) ** 2 + np.asarray(dy) ** 2))

    @property
    def lateral_radius_um(self) -> float:
        """The 1/e^2 lateral radius of the coupling at the axial optimum [um]."""
        return float(np.sqrt(2.0 / self._amp_kappa(0.0)[1]))

    @property
    def rayleigh_um(self) -> float:
        """The mean Rayleigh range of the two waists [um] (the axial length scale)."""
        return float(np.pi * 0.5 * (self.waist1_um**2 + self.waist2_um**2) / self.wavelength_um)

    def rate(self, points, theta) -> np.ndarray:
        """Mean registered rate [1/s] at ``points`` (n, 3) [um] for ``theta = (x0, y0, z0, s)``."""
        return self.rate_and_jacobian(points, theta)[0]

    def rate_and_jacobian(self, points, theta):
        """The mean rate (n,) and its derivatives with respect to ``theta`` (n, 4).

        ``points`` may be a :class:`Design` (the same points, prepared once for many calls).
        """
        design = points if isinstance(points, Design) else Design(points)
        p = design.points
        x0, y0, z0, s = theta
        dx, dy = p[:, 0] - x0, p[:, 1] - y0
        # The axial terms depend on z only, and probes share few z values (a search or a
        # round of lateral probes stays at one z): evaluate them once per distinct z.
        du = design.z_unique - z0
        h = 1e-3 * self.rayleigh_um
        k = du.size
        amp3, kap3 = self._amp_kappa(np.concatenate([du, du + h, du - h]))  # one call: elementwise, same values
        amp_u, amp_pu, amp_mu = amp3[:k], amp3[k : 2 * k], amp3[2 * k :]
        kap_u, kap_pu, kap_mu = kap3[:k], kap3[k : 2 * k], kap3[2 * k :]
        inv = design.z_index
        amp, kap = amp_u[inv], kap_u[inv]
        r2 = dx * dx + dy * dy
        eta = amp * np.exp(-kap * r2)
        a = self.signal_hz * np.exp(s)
        true = a * eta + self.noise_hz
        m = true / (1 + true * self.dead_time_s)
        dm = a / (1 + true * self.dead_time_s) ** 2  # g'(R) * P e^s
        deta_dd = eta * (((amp_pu - amp_mu) / (2 * h * amp_u))[inv] - r2 * (kap_pu - kap_mu)[inv] / (2 * h))
        jac = np.empty((p.shape[0], 4))
        dme = dm * eta
        jac[:, 0] = dme * 2 * kap * dx
        jac[:, 1] = dme * 2 * kap * dy
        jac[:, 2] = -dm * deta_dd
        jac[:, 3] = dme
        return m, jac

    def fisher(self, points, gates_s, theta) -> np.ndarray:
        """Poisson Fisher information about ``theta`` of counting ``gates_s`` at ``points`` (4, 4)."""
        m, jac = self.rate_and_jacobian(points, theta)
        w = np.asarray(gates_s, dtype=float) * np.ones(len(m)) / m
        return (jac * w[:, None]).T @ jac

    def neg_log_likelihood(self, theta, points, counts, gates_s):
        """``sum(mu - N log mu)`` and its gradient with respect to ``theta``."""
        m, jac = self.rate_and_jacobian(points, theta)
        mu = gates_s * m
        value = float(np.sum(mu - counts * np.log(mu)))
        return value, jac.T @ (gates_s - counts / m)

    def _neg_log_likelihood_few(self, theta, design: Design, counts: list, gates_s: list):
        """:meth:`neg_log_likelihood` and the Fisher information in plain floats, for the few points of most fits.

        Returns ``(value, gradient (4,), fisher (4, 4))``: no numpy call per term.
        """
        k = 2 * math.pi / self.wavelength_um
        z1 = math.pi * self.waist1_um**2 / self.wavelength_um
        beta = k / (2 * math.pi * self.waist2_um**2 / self.wavelength_um)
        half_k = 0.5 * k
        amp0 = 4 * (half_k / z1) * beta / (half_k / z1 + beta) ** 2
        h = 1e-3 * self.rayleigh_um

        def amp_kappa(d):
            den = d * d + z1 * z1
            re, im = half_k * z1 / den, half_k * d / den
            s2 = (re + beta) ** 2 + im * im
            return 4 * re * beta / s2 / amp0, 2 * beta * (re * re + im * im + beta * re) / s2

        x0, y0, z0, s = (float(v) for v in theta)
        axial = []
        for zu in design.z_list:
            d = zu - z0
            amp, kap = amp_kappa(d)
            amp_p, kap_p = amp_kappa(d + h)
            amp_m, kap_m = amp_kappa(d - h)
            axial.append((amp, kap, (amp_p - amp_m) / (2 * h * amp), (kap_p - kap_m) / (2 * h)))
        a = self.signal_hz * math.exp(s)
        tau, noise = self.dead_time_s, self.noise_hz
        value = g0 = g1 = g2 = g3 = 0.0
        f00 = f01 = f02 = f03 = f11 = f12 = f13 = f22 = f23 = f33 = 0.0
        for (px, py, _), iz, n_c, s_g in zip(design.point_list, design.index_list, counts, gates_s):
            amp, kap, damp, dkap = axial[iz]
            dx, dy = px - x0, py - y0
            r2 = dx * dx + dy * dy
            eta = amp * math.exp(-kap * r2)
            true = a * eta + noise
            m = true / (1 + true * tau)
            dm = a / (1 + true * tau) ** 2
            mu = s_g * m
            value += mu - n_c * math.log(mu)
            w = s_g - n_c / m
            dme = dm * eta
            j0, j1, j2, j3 = dme * 2 * kap * dx, dme * 2 * kap * dy, -dme * (damp - r2 * dkap), dme
            g0 += w * j0
            g1 += w * j1
            g2 += w * j2
            g3 += w * j3
            v = s_g / m  # Poisson: F = sum (gate / m) grad(m) grad(m)^T
            f00 += v * j0 * j0
            f01 += v * j0 * j1
            f02 += v * j0 * j2
            f03 += v * j0 * j3
            f11 += v * j1 * j1
            f12 += v * j1 * j2
            f13 += v * j1 * j3
            f22 += v * j2 * j2
            f23 += v * j2 * j3
            f33 += v * j3 * j3
        fisher = np.array([[f00, f01, f02, f03], [f01, f11, f12, f13], [f02, f12, f22, f23], [f03, f13, f23, f33]])
        return value, np.array([g0, g1, g2, g3]), fisher

    def fit(self, points, counts, gates_s, starts, prior_mean, prior_sigma, bounds=None) -> tuple[np.ndarray | None, float]:
        """Maximum a-posteriori ``theta`` from several ``starts``: ``(theta, -log posterior)``.

        The Gaussian prior (``prior_mean``, ``prior_sigma``, 4 each) regularises what the counts
        cannot tell (the axial side of the peak, before any axial probe). ``(None, inf)`` when
        no start gives a finite value (or ``starts`` is empty).
        """
        mean, sig = np.asarray(prior_mean, dtype=float), np.asarray(prior_sigma, dtype=float)
        scale = np.array([1.0, 1.0, 0.1 * self.rayleigh_um, 0.05])  # well-conditioned coordinates
        counts, gates_s = np.asarray(counts, dtype=float), np.asarray(gates_s, dtype=float)
        points = points if isinstance(points, Design) else Design(points)

        few = len(points.points) <= _FEW_POINTS
        n_list, s_list = counts.tolist(), gates_s.tolist()
        precision = 1.0 / sig**2
        outer = np.outer(scale, scale)

        def objective(u):
            th = u * scale
            if few:
                v, g, f = self._neg_log_likelihood_few(th, points, n_list, s_list)
            else:
                m, jac = self.rate_and_jacobian(points, th)
                mu = gates_s * m
                v, g = float(np.sum(mu - counts * np.log(mu))), jac.T @ (gates_s - counts / m)
                f = (jac * (gates_s / m)[:, None]).T @ jac
            z = (th - mean) / sig
            return v + 0.5 * float(z @ z), (g + z / sig) * scale, (f + np.diag(precision)) * outer

        if bounds is None:
            lo, hi = np.full(4, -np.inf), np.full(4, np.inf)
        else:
            lo, hi = np.array([b[0] for b in bounds]) / scale, np.array([b[1] for b in bounds]) / scale
        best: tuple[np.ndarray | None, float] = (None, np.inf)
        tried = set()
        for start in starts:
            u0 = np.clip(np.asarray(start, dtype=float) / scale, lo, hi)
            if tuple(u0.tolist()) in tried:
                continue  # the same start gives the same answer (the first fit: estimate = prior mean)
            tried.add(tuple(u0.tolist()))
            u, value = projected_scoring(objective, u0, lo, hi)
            if value < best[1]:
                best = (u * scale, value)
        return best

    def design_radius_um(self) -> float:
        """The lateral offset of largest radial Fisher information ``(dm/dr)^2 / m`` at the peak [um]."""
        from scipy.optimize import minimize_scalar

        rho = self.lateral_radius_um
        info = lambda r: -float(self.fisher([[r, 0.0, 0.0]], 1.0, (0.0, 0.0, 0.0, 0.0))[0, 0])  # noqa: E731
        return float(minimize_scalar(info, bounds=(1e-3 * rho, 2 * rho), method="bounded").x)

    def axial_design_um(self, speed_um_per_s: float, settle_s: float) -> float:
        """The axial offset of largest Fisher information about ``z0`` per second of travel [um].

        Axial probes are long moves (the peak is ~100x wider along z), so the cost that matters
        is ``d / speed + settle``, not the gate: maximise ``F_zz(d) / (d / speed + settle)``.
        """
        from scipy.optimize import minimize_scalar

        zr = self.rayleigh_um

        def info(d):
            return -float(self.fisher([[0.0, 0.0, d]], 1.0, (0.0, 0.0, 0.0, 0.0))[2, 2]) / (d / speed_um_per_s + settle_s)

        return float(minimize_scalar(info, bounds=(1e-3 * zr, 3 * zr), method="bounded").x)


def _design_offsets(model: PeakModel, speed_um_per_s: float, settle_s: float) -> tuple[float, float]:
    """``(design_radius_um, axial_design_um)`` of ``model``, with its rates to 3 digits (cached).

    Both optimisations cost ~1 ms each and depend on the rates only through the signal-to-noise
    ratio, weakly: an attempt on a crystal a few mK warmer reuses the last one's.
    """
    key = dataclasses.replace(model, signal_hz=float(f"{model.signal_hz:.3g}"), noise_hz=float(f"{model.noise_hz:.3g}"))
    return _design_offsets_cached(key, float(speed_um_per_s), float(settle_s))


@functools.lru_cache(maxsize=64)
def _design_offsets_cached(model: PeakModel, speed_um_per_s: float, settle_s: float) -> tuple[float, float]:
    return model.design_radius_um(), model.axial_design_um(speed_um_per_s, settle_s)


@functools.lru_cache(maxsize=16)
def spiral_points(spacing_um: float, r_max_um: float):
    """Square-grid points around the axis, nearest first (a spiral outwards) [um] (a tuple, cached)."""
    n = int(np.ceil(r_max_um / spacing_um))
    ii, jj = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    xy = np.column_stack([ii.ravel(), jj.ravel()]) * spacing_um
    r = np.hypot(xy[:, 0], xy[:, 1])
    order = np.lexsort((np.arctan2(xy[:, 1], xy[:, 0]), np.round(r / spacing_um, 6)))
    return tuple(tuple(p) for p in xy[order][np.hypot(xy[order][:, 0], xy[order][:, 1]) <= r_max_um].tolist())


class ModelBasedController(Controller):
    """Fits the coupling peak to the counts by maximum likelihood and probes its flanks.

    Start: one count where the fibre is. With no signal (every count within ``detect_sigma``
    of the noise), a coarse search: a square-grid spiral around the axis at Z0, one 1/e^2
    lateral tolerance apart, until counts rise above noise. Then rounds of:

    1. *Check*: move laterally to the estimate (keeping z, unless the lateral estimate is
       settled and the fit says this z cannot reach the target: then to the estimated z too)
       and count ``verify_counts`` (at the target rate); count again (``rechecks``) while the
       refit still predicts the target there.
    2. *Probe*: if the lateral position limits, three flank points at the Fisher-optimal radius
       ``r*`` around the estimate, 120 deg apart (rotated 60 deg each round), at the current z;
       each gate gives ``probe_sigma_um``. If z limits: first one probe half way towards the
       estimated z (which side of the axial peak?), then checks at the estimated z, and after
       two failed ones the axial flanks ``z0 +/- d*``.
    3. Refit (MAP, multi-start) after every check and every round of probes. A round without
       any signal resumes the search.

    Args:
        cfg: the settings.
        source: the source model; gives the optics (waists, wavelength) and the detector's dead
            time (default: the embedded default source). The controller never reads where the
            peak is (``task.truth``).
    """

    name = "model"

    def __init__(self, cfg: ModelBasedConfig | None = None, source: SourceModel | None = None):
        self.cfg = cfg or ModelBasedConfig()
        src = source if source is not None else SourceModel.from_config(SourceConfig(), BenchConfig())
        self._waists = src.coupling.waists_um
        self._lam_um = src.coupling.wavelength_nm * 1e-3 / src.coupling.medium_index
        self._tau = src.detector.dead_time_s

    def peak_model(self, task: AlignTask) -> PeakModel:
        """The count-rate model for this task (known shape and rates, unknown position)."""
        return PeakModel.for_task(self._waists, self._lam_um, self._tau, task)

    def run(self, task: AlignTask, rng: np.random.Generator, history=()):
        """The controller's requests (see the class docstring).

        Args:
            history: readings another controller took in this attempt (:class:`Reading`s, e.g.
                sac_mission's before it hands over): they enter the likelihood like the
                controller's own, so a takeover does not start from nothing.
        """
        at = _Attempt(self.cfg, self.peak_model(task), task)
        for reading in history:
            at.record(reading)
        at.record((yield Measure(at.verify_gate)))  # where we are: the fibre may already be aligned
        searching = not at.significant()
        while True:
            if searching:  # coarse search: counts are indistinguishable from noise
                yield from at.search()
                searching = False
            at.est = at.fit(at.est)
            i_round = len(at.counts)
            yield from at.check()
            yield from at.probe(*at.probe_design())
            at.rounds += 1
            if not at.significant(i_round):  # a whole round without signal: the earlier one was a fluke
                searching = True
            elif at.axial_tries >= _RESTART_AXIAL_ROUNDS:
                at.restart()


def _to_stage(p) -> MoveTo:
    """The stage move to the Cartesian point ``p`` = (x, y, z) [um]."""
    r, th = cylindrical(p[0], p[1])
    return MoveTo(r, th, float(p[2]))


class _Attempt:
    """One attempt's readings, fit and search state (:meth:`ModelBasedController.run` steps it).

    The generators (:meth:`search`, :meth:`check`, :meth:`probe`) are delegated to with
    ``yield from``, so the requests and their order are the controller's own.
    """

    def __init__(self, cfg: ModelBasedConfig, model: PeakModel, task: AlignTask):
        st = task.stage
        self.cfg, self.model, self.task = cfg, model, task
        rho = model.lateral_radius_um
        self.r_star, self.d_star = _design_offsets(model, st.speed_um_per_s, st.settle_s)
        self.prior_mean = np.array([0.0, 0.0, task.z0_um, 0.0])
        self.prior_sig = np.array([cfg.prior_lateral_sigma_um, cfg.prior_lateral_sigma_um, cfg.prior_axial_sigma_um, cfg.amplitude_sigma])
        lat, ax = st.r_max_um + 3 * rho, 3 * model.rayleigh_um
        self.bounds = [(-lat, lat), (-lat, lat), (st.z_min_um - ax, st.z_max_um + ax), (-3.0, 1.0)]
        self.verify_gate = cfg.verify_counts / max(task.target_rate_hz, 1e-9)
        self.pts: list = []
        self.counts: list = []
        self.gates: list = []
        self.noise = task.noise_rate_hz
        self.est = self.prior_mean.copy()
        self.z_cur = float(task.start[2])
        self.spiral, self.spiral_i = spiral_points(cfg.search_spacing_fraction * rho, st.r_max_um), 0
        self.rounds = self.axial_tries = self.disbelieved = 0

    def record(self, reading) -> None:
        x, y = cartesian(reading.position[0], reading.position[1])
        self.pts.append((x, y, reading.position[2]))
        self.counts.append(reading.counts)
        self.gates.append(reading.elapsed_s)

    def significant(self, i0: int = 0) -> bool:
        """Whether a reading from ``i0`` on rises ``detect_sigma`` above the noise."""
        n, s = np.asarray(self.counts[i0:], float), np.asarray(self.gates[i0:], float)
        return n.size > 0 and bool(np.max((n - self.noise * s) / np.sqrt(self.noise * s + 1.0)) > self.cfg.detect_sigma)

    def fit(self, est):
        """The MAP peak from the last readings, multi-start from ``est``, the prior and the best point."""
        # The last _FIT_WINDOW readings: in a mission the optimum moves while an episode runs,
        # and an episode that cannot succeed (the optimum out of reach) would refit ever more.
        n, s = np.asarray(self.counts[-_FIT_WINDOW:], float), np.asarray(self.gates[-_FIT_WINDOW:], float)
        p = np.asarray(self.pts[-_FIT_WINDOW:])
        excess = (n - self.noise * s) / np.maximum(s, 1e-9)
        best = p[int(np.argmax(excess))]
        starts = [est, self.prior_mean, np.array([best[0], best[1], est[2], 0.0])]
        weights = np.clip(excess, 0, None)
        if weights.sum() > 0:  # the counts barely tell the side of the axial peak: try the mirror
            zbar = float(np.average(p[:, 2], weights=weights))
            starts.append(np.array([est[0], est[1], 2 * zbar - est[2], est[3]]))
        theta, _ = self.model.fit(p, n, s, starts[: self.cfg.fit_starts], self.prior_mean, self.prior_sig, self.bounds)
        return theta

    def lateral_sigma(self, theta) -> float:
        f = self.model.fisher(np.asarray(self.pts), np.asarray(self.gates), theta) + np.diag(1.0 / self.prior_sig**2)
        cov = np.linalg.inv(f)
        return float(np.sqrt(np.max(np.linalg.eigvalsh(cov[:2, :2]))))

    def gate_for(self, point, theta, direction, sigma_um) -> float:
        """The gate that measures ``theta`` along ``direction`` to ``sigma_um`` at ``point`` [s]."""
        m, jac = self.model.rate_and_jacobian([point], theta)
        info = float((jac[0, :3] @ direction) ** 2 / m[0])  # per second, along the probe's direction
        return float(np.clip(1.0 / (max(info, 1e-12) * sigma_um**2), self.cfg.min_gate_s, self.cfg.max_gate_s))

    def predicted(self, theta, point) -> float:
        return float(self.model.rate([point], theta)[0])

    def search(self):
        """The coarse search: the spiral at the estimated z until counts rise above noise."""
        i0 = len(self.counts)
        z_search = float(self.est[2])
        while not self.significant(i0):
            x, y = self.spiral[self.spiral_i % len(self.spiral)]
            self.spiral_i += 1
            self.z_cur = (yield _to_stage((x, y, z_search)))[2]
            self.record((yield Measure(self.cfg.search_gate_s)))

    def check(self):
        """Move to the estimate and count there, again while the refit still predicts the target."""
        cfg, est, target = self.cfg, self.est, self.task.target_rate_hz
        # The check: at the estimate, but along z only when the counts say the current z cannot
        # reach the target (the axial side of the peak is the weakest-known parameter).
        settled = self.lateral_sigma(est) < cfg.lateral_settled_um
        axial_short = settled and self.predicted(est, (est[0], est[1], self.z_cur)) < target
        z_goal = float(est[2]) if axial_short else self.z_cur
        here = yield _to_stage((est[0], est[1], z_goal))
        self.z_cur = here[2]
        here = (*cartesian(here[0], here[1]), self.z_cur)
        for _ in range(1 + cfg.rechecks):
            self.record((yield Measure(self.verify_gate)))
            self.est = est = self.fit(est)
            if self.predicted(est, here) < target:
                break  # the fit no longer believes this point is aligned: probe

    def probe_design(self) -> tuple[list, list]:
        """This round's probe points and, for each, (direction, sigma) of the gate."""
        cfg, est, z_cur = self.cfg, self.est, self.z_cur
        settled = self.lateral_sigma(est) < cfg.lateral_settled_um
        believes = self.predicted(est, (est[0], est[1], z_cur)) >= self.task.target_rate_hz
        # Checks at a settled lateral estimate that keep failing while the fit still predicts the
        # target there: the fit has absorbed an axial offset into the amplitude (a defocused peak
        # looks like a dimmer one laterally), so z is what limits, whatever the fit says.
        self.disbelieved = self.disbelieved + 1 if settled and believes else 0
        axial_short = settled and (not believes or self.disbelieved >= _DISBELIEF_ROUNDS)
        design: list = []
        dirs: list = []
        if not axial_short:  # the lateral position is what limits: three flank probes
            for k in range(3):
                phi = self.rounds * np.pi / 3 + np.pi / 6 + k * 2 * np.pi / 3
                design.append((est[0] + self.r_star * np.cos(phi), est[1] + self.r_star * np.sin(phi), z_cur))
                dirs.append((np.array([np.cos(phi), np.sin(phi), 0.0]), cfg.probe_sigma_um))
        elif self.axial_tries == 0:  # z limits: which side? One probe half way towards the estimate
            step = max(0.5 * abs(est[2] - z_cur), 0.25 * self.d_star)
            design.append((est[0], est[1], z_cur + np.copysign(step, est[2] - z_cur)))
            dirs.append((np.array([0.0, 0.0, 1.0]), cfg.axial_probe_sigma_um))
        elif self.axial_tries >= 2:  # checks at the estimated z keep failing: the axial flanks
            for sign in (1.0, -1.0):
                design.append((est[0], est[1], est[2] + sign * self.d_star))
                dirs.append((np.array([0.0, 0.0, 1.0]), cfg.axial_probe_sigma_um))
        # else: the next check simply goes to the estimated z (the move is due anyway)
        self.axial_tries += int(axial_short)
        return design, dirs

    def probe(self, design: list, dirs: list):
        """Move to each probe point and count for the gate that measures its direction."""
        for point, (direction, sigma) in zip(design, dirs):
            reached = yield _to_stage(point)
            self.z_cur = reached[2]
            x, y = cartesian(reached[0], reached[1])
            self.record((yield Measure(self.gate_for((x, y, self.z_cur), self.est, direction, sigma))))

    def restart(self) -> None:
        """Forget all but the last round's readings and start afresh from the best of them."""
        # Round after round of axial probes and no success: the readings no longer describe one
        # peak (it moved under the fit: a knock mid-attempt, or drift over a long one). Forget all
        # but the last round and start afresh from the best of them: the lateral flanks first.
        del self.pts[:-_RESTART_KEEP], self.counts[:-_RESTART_KEEP], self.gates[:-_RESTART_KEEP]
        n, s = np.asarray(self.counts, float), np.asarray(self.gates, float)
        bx, by, bz = self.pts[int(np.argmax(n / np.maximum(s, 1e-9)))]
        self.est = np.array([bx, by, bz, self.est[3]])
        self.axial_tries = self.disbelieved = 0
