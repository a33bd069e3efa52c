"""Mechanical disturbances of the coupling bench: a mount that relaxes, knocked by vibration events.

The fibre's optimum sits on a mount whose offset ``x`` (per axis, [um]) is an
Ornstein–Uhlenbeck process (Uhlenbeck & Ornstein, Phys. Rev. 36, 823 (1930); Gardiner,
*Stochastic Methods*, 4th ed., sec. 3.8.4)::

    dx = -x / tau dt + sigma_c sqrt(2 / tau) dW          (creep, relaxing with time constant tau)
    x -> x + d                                           (a vibration event knocks the mount by d)

``sigma_c`` is the creep's stationary spread per axis and ``tau`` the mount's relaxation time:
a knock decays as ``d exp(-t / tau)`` — the mount springs back instead of random-walking
millimetres. Over any step ``dt`` the transition is exact (Gillespie, Phys. Rev. E 54, 2084
(1996), eq. 1.3)::

    x(t + dt) = x(t) a + sigma_c sqrt(1 - a^2) n,   a = exp(-dt / tau),   n ~ N(0, 1)

Each event kind is a Poisson process of ``rate_per_day`` (or fires with ``probability`` at
each eclipse exit) with normal knocks of ``lateral_sigma_um`` per lateral axis and
``axial_sigma_um`` axially. The stationary variance per axis is then, by Campbell's theorem
for shot noise with exponential pulses (Rice, Bell Syst. Tech. J. 23, 282 (1944), sec. 1.4)::

    var = sigma_c^2 + (tau / 2) sum_k r_k s_k^2          (r_k: events per second, s_k: knock spread)

(:func:`stationary_sigma_um`). Eclipse-exit knocks come once per orbit, not as a Poisson
process, but averaged over the orbit phase the same sum holds with ``r = probability / period``.

**Where the default numbers come from.** The knocks stand for quasi-static shifts of the
fibre (a joint or adhesive that slips when the structure is loaded), not for microvibration
itself: reaction-wheel harmonics (tens of Hz to kHz; e.g. Mankour et al., Aeronaut. J. (2024),
doi:10.1017/aer.2024.33) average out over the 1–120 s count gates and are not modelled. No
published on-orbit record of fibre-mount shifts was found; every disturbance number below and
in ``scenarios/*.yaml`` is therefore **assumed**, sized so that a typical knock costs a few
percent of coupling and the larger ones exceed the 90 % lateral tolerance (~7 um). The
relaxation time (12 h) is assumed too: longer than an orbit, so that a knock needs a
recalibration, and short enough that the optimum stays inside the stage's travel: with the
default events, 16 simulated years of the pure process reached the stage's near end once with
12 h, against 5 times with 24 h (the knocks are heavy-tailed: a 3-sigma thruster knock is
1.2 mm).

Randomness: each source draws from its own named stream (:mod:`mission.streams`) and draws
the same numbers whatever its sigmas (a sigma of 0 scales a drawn normal to 0), so variants
share their random numbers. Pure numpy: the SimPy processes of :mod:`mission.engine` call these.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .errors import ScenarioError
from .schema import spec

__all__ = [
    "DEFAULT_EVENTS",
    "DisturbanceConfig",
    "Mount",
    "VibrationEvent",
    "clamp_to_travel",
    "creep_sigma_um",
    "displacement",
    "eclipse_exit_knock",
    "poisson_gap_s",
    "relax",
    "stationary_sigma_um",
    "transition",
]


@dataclass(frozen=True)
class VibrationEvent:
    """One kind of mechanical event that knocks the fibre."""

    name: str = spec(doc="what the event is (e.g. wheel_desaturation); names its random stream")
    trigger: Literal["poisson", "eclipse_exit"] = spec("poisson", doc="a Poisson process, or once at each eclipse exit")
    rate_per_day: float = spec(0.0, doc="mean events per day (trigger: poisson)", ge=0, le=1e5)
    probability: float = spec(1.0, doc="chance the event happens at each trigger (trigger: eclipse_exit)", ge=0, le=1)
    lateral_sigma_um: float = spec(0.0, doc="standard deviation of the lateral knock per axis [um]", ge=0, le=1e4)
    axial_sigma_um: float = spec(0.0, doc="standard deviation of the axial knock [um]", ge=0, le=1e5)


#: Defaults for a ~100 kg LEO satellite (all **assumed**, see the module docstring):
#: momentum dumps a few times a day (magnetorquer or thruster desaturation), an orbit-keeping
#: burn every few days, and a thermal snap ("clank" of a joint or deployable) at 30 % of the
#: eclipse exits. Stationary spread with the default creep and a 12 h relaxation, on leo
#: (15.2 eclipse exits a day): 9.3 um per lateral axis, 214 um axially
#: (:func:`stationary_sigma_um`), against the stage's 500 um radius and the 1,380 um between
#: the optimum Z0 and the stage's near end.
DEFAULT_EVENTS = (
    VibrationEvent("wheel_desaturation", "poisson", 4.0, 1.0, 5.0, 150.0),
    VibrationEvent("thruster_firing", "poisson", 0.3, 1.0, 15.0, 400.0),
    VibrationEvent("eclipse_exit_snap", "eclipse_exit", 0.0, 0.3, 6.0, 100.0),
)


@dataclass(frozen=True)
class DisturbanceConfig:
    """The mount (relaxation, creep) and the vibration events that knock it."""

    events: tuple[VibrationEvent, ...] = spec(doc="kinds of vibration event", factory=lambda: DEFAULT_EVENTS)
    relaxation_time_h: float = spec(12.0, doc="relaxation time of the mount: a knock or creep offset decays as exp(-t/tau) [h] (assumed)", gt=0, le=1e5)
    creep_lateral_sigma_um: float = spec(
        2.0, doc="stationary spread of the mount's creep per lateral axis [um] (assumed; 0.82 um/sqrt(h) at short times with tau = 12 h)", ge=0, le=1e4
    )
    creep_axial_sigma_um: float = spec(2.0, doc="stationary spread of the mount's axial creep [um] (assumed)", ge=0, le=1e5)

    def validate(self, path: str) -> None:
        names = [e.name for e in self.events]
        for i, name in enumerate(names):
            if names.index(name) != i:
                raise ScenarioError(f"{path}.events[{i}].name", name, "event names must be unique (each names its own random stream)")

    @property
    def tau_s(self) -> float:
        """The relaxation time [s]."""
        return self.relaxation_time_h * 3600.0


# --- knocks ---------------------------------------------------------------------------------


def displacement(event: VibrationEvent, rng: np.random.Generator) -> np.ndarray:
    """The knock ``(dx, dy, dz)`` of one event [um]; always draws three normals."""
    n = rng.standard_normal(3)
    return n * np.array([event.lateral_sigma_um, event.lateral_sigma_um, event.axial_sigma_um])


def poisson_gap_s(event: VibrationEvent, rng: np.random.Generator) -> float:
    """The time to the next event of a Poisson kind [s] (inf at rate 0); always draws one exponential."""
    e = rng.standard_exponential()
    return float(e * 86400.0 / event.rate_per_day) if event.rate_per_day > 0 else float("inf")


def eclipse_exit_knock(event: VibrationEvent, rng: np.random.Generator) -> np.ndarray | None:
    """At one eclipse exit: the knock, or None when the event does not happen (draws the same either way)."""
    fires = rng.random() < event.probability
    d = displacement(event, rng)
    return d if fires else None


# --- the mount: an Ornstein-Uhlenbeck offset ---------------------------------------------------


def creep_sigma_um(cfg: DisturbanceConfig) -> np.ndarray:
    """The creep's stationary spread per axis ``(x, y, z)`` [um]."""
    return np.array([cfg.creep_lateral_sigma_um, cfg.creep_lateral_sigma_um, cfg.creep_axial_sigma_um])


def transition(dt_s: float, tau_s: float) -> tuple[float, float]:
    """``(a, b)`` of the exact OU step over ``dt_s``: mean ``a x``, spread ``b sigma`` (Gillespie 1996, eq. 1.3)."""
    a = float(np.exp(-dt_s / tau_s))
    return a, float(np.sqrt(-np.expm1(-2.0 * dt_s / tau_s)))  # expm1: exact for dt << tau


def relax(offset_um: np.ndarray, dt_s: float, cfg: DisturbanceConfig) -> np.ndarray:
    """The mean of the offset after ``dt_s``: it decays towards 0 as ``exp(-dt / tau)`` [um]."""
    return np.asarray(offset_um, dtype=float) * np.exp(-dt_s / cfg.tau_s)


def stationary_sigma_um(cfg: DisturbanceConfig, eclipse_exits_per_day: float = 0.0) -> np.ndarray:
    """The analytic stationary spread of the mount's offset per axis, creep and knocks ``(x, y, z)`` [um].

    ``var = sigma_c^2 + (tau / 2) sum_k r_k s_k^2`` (Campbell's theorem; module docstring).

    Args:
        cfg: the disturbances.
        eclipse_exits_per_day: how often eclipse-exit events are triggered (about one per orbit).
    """
    var = creep_sigma_um(cfg) ** 2
    for e in cfg.events:
        rate_per_s = (e.rate_per_day if e.trigger == "poisson" else e.probability * eclipse_exits_per_day) / 86400.0
        s = np.array([e.lateral_sigma_um, e.lateral_sigma_um, e.axial_sigma_um])
        var = var + 0.5 * cfg.tau_s * rate_per_s * s**2
    return np.sqrt(var)


def _ou_step(a: float, x: float, e: float) -> float:
    """One step of the creep's recursion ``x' = e + a x``."""
    return e + a * x


class Mount:
    """The mount's offset over a mission: OU creep on its own clock plus knocks that relax [um].

    The offset is the sum of the creep, an OU process sampled every ``grid_s`` from the creep
    stream (exact steps, generated in fixed blocks, linear between samples), and the knocks,
    ``sum d_k exp(-(t - t_k) / tau)`` in closed form; the OU's linearity makes the sum exact.
    Its values depend on the stream and the knocks only, never on when it is asked: every
    controller, however it steps, sees the same offset at the same time.

    Args:
        cfg: the disturbances.
        rng: the ``creep`` stream.
        grid_s: the creep's sampling step [s] (the mission's ``step_s``).
        block: creep samples drawn at a time.
    """

    def __init__(self, cfg: DisturbanceConfig, rng: np.random.Generator, grid_s: float, block: int = 2048):
        self.cfg = cfg
        self.rng = rng
        self.grid_s = float(grid_s)
        self.block = int(block)
        self.tau_s = cfg.tau_s
        self._a, b = transition(self.grid_s, self.tau_s)
        self._noise = b * creep_sigma_um(cfg)
        self._blocks: dict[int, np.ndarray] = {}  # block number -> samples (block + 1, 3); the last two kept
        self._last = np.zeros(3)  # the creep at the end of the newest block (the fibre starts aligned: 0)
        self._newest = -1
        self._kick_t = 0.0
        self._kick = np.zeros(3)

    def _samples(self, k: int) -> np.ndarray:
        while self._newest < k:
            noise = self.rng.standard_normal((self.block, 3)) * self._noise
            # x[n] = noise[n] + a x[n-1]: the exact OU recursion, the same floating-point operations
            # in the same order as scipy.signal.lfilter([1], [1, -a], ...) (tested), without the
            # ~0.5 s that importing scipy.signal costs every process (a sweep's every worker).
            step = functools.partial(_ou_step, self._a)
            steps = np.column_stack([list(itertools.accumulate(noise[:, j].tolist(), step, initial=float(self._last[j])))[1:] for j in range(3)])
            self._newest += 1
            self._blocks[self._newest] = np.vstack([self._last, steps])
            self._last = steps[-1]
            self._blocks.pop(self._newest - 2, None)
        if k not in self._blocks:
            raise ValueError(f"Mount: t is more than a block ({self.block * self.grid_s:g} s) before the newest query")
        return self._blocks[k]

    def creep_at(self, t_s: float) -> np.ndarray:
        """The creep part of the offset at ``t_s`` [um]."""
        pos = max(t_s, 0.0) / self.grid_s
        i = int(pos)
        k, j = divmod(i, self.block)
        s = self._samples(k)
        frac = pos - i
        return s[j] + frac * (s[j + 1] - s[j]) if frac > 0 else s[j].copy()

    def knocks_at(self, t_s: float) -> np.ndarray:
        """The knocks' part of the offset at ``t_s`` (at or after the last knock) [um]."""
        return self._kick * np.exp(-(t_s - self._kick_t) / self.tau_s)

    def knock(self, t_s: float, dxyz: np.ndarray) -> None:
        """A vibration event at ``t_s`` (knocks come in time order)."""
        self._kick = self.knocks_at(t_s) + np.asarray(dxyz, dtype=float)
        self._kick_t = float(t_s)

    def offset_at(self, t_s: float) -> np.ndarray:
        """The mount's offset ``(dx, dy, dz)`` at ``t_s`` [um]."""
        return self.creep_at(t_s) + self.knocks_at(t_s)


def clamp_to_travel(offset_um: np.ndarray | Sequence[float], z0_um: float, stage) -> tuple[np.ndarray, bool]:
    """The optimum's offset held inside the stage's travel (the mount's end stops), and whether it was held.

    A fibre mount's range is built inside the stage's travel (``r <= r_max_um`` laterally,
    ``z_min_um <= Z0 + dz <= z_max_um``): an offset beyond it rests on the end stop.

    Args:
        offset_um: ``(dx, dy, dz)`` of the optimum from nominal [um].
        z0_um: the nominal optimum's lens separation [um].
        stage: the :class:`~mission.source.bench.Stage` (travel limits).
    """
    dx, dy, dz = (float(v) for v in offset_um)
    r = float(np.hypot(dx, dy))
    held = False
    if r > stage.r_max_um:
        dx, dy = dx * stage.r_max_um / r, dy * stage.r_max_um / r
        held = True
    z = min(max(z0_um + dz, stage.z_min_um), stage.z_max_um)
    if z != z0_um + dz:
        dz, held = z - z0_um, True
    return np.array([dx, dy, dz]), held
