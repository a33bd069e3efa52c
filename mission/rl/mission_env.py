"""``mission/FiberAlignMission-v0``: the mission-grade alignment MDP, on a widening training set.

## Description
The fibre-alignment problem of ``FiberAlign-v0`` with the translation-invariant state of
:mod:`mission.controllers.mission_mdp` (positions relative to the best point seen, rates
relative to the predicted ``c_max``, a log-count feature) and Cartesian actions. Its start
distribution widens with :attr:`FiberAlignMissionEnv.difficulty` (0: the benchmark's, 1: the
mission set), which the trainer raises over ``curriculum_steps`` (a curriculum from the
benchmark's distribution outwards). At difficulty ``d``:

* start and optimum are shifted together by a common vector (uniform over a disc of radius
  ``d x train_shift_lateral_max_um``, within ``+/- d x train_shift_axial_max_um``): the state
  cannot see it except through the stage's travel limits;
* with probability ``d x train_kick_share`` the start is the optimum plus a *kick*: how a
  mission recalibration begins, from where the last one left the fibre after the mount was
  knocked. With ``train_kicks: events`` (the default) the kick is one of the scenario's own
  vibration events (:mod:`mission.disturbances`), chosen in proportion to how often each kind
  happens (an eclipse-exit kind ``probability`` times per orbit), its knock drawn with that
  kind's sigmas; with ``fixed``, normal with ``train_kick_lateral_sigma_um`` per lateral axis
  and ``train_kick_axial_sigma_um`` axially. Otherwise the benchmark's start offsets;
* the source rate is ``U(1 - d (1 - train_rate_min_fraction), 1)`` x its peak (the crystal
  off its best temperature), and ``c_max`` in the state is that rate's prediction;
* the optimum drifts by a random walk of ``d x train_drift_*_um`` per step;
* with probability ``d x train_limit_share`` the optimum lies within one full step of a travel
  limit (the lateral edge, the near or the far axial end, equally often) and the start is a
  kick from it, so that the policy meets the end stops it can see in its state;
* **domain randomisation** over the world the on-board models do not know (issue 22): with
  probability ``d`` the lens is one of ``train_worlds`` aberrated lenses (spherical in
  ``[0, train_aberration_max_waves]``, astigmatism in ``[-max, max]``, drawn once per run), the
  beam meets the fibre at a static tilt uniform over a disc of ``d x train_tilt_max_mrad``,
  and the ``c_max`` of the state is the true aligned rate x ``(1 + b)``, ``b`` uniform in
  ``+/- d x train_bias_max`` (the on-board estimate's error).

## Action space
``Box(-1, 1, (3,))``: ``(dx, dy, dz)`` scaled by ``xy_step_max_um`` and ``z_step_max_um``.

## Observation space
``Box(float32, (6 N + 2,))``, N = ``observations``: see :mod:`mission.controllers.mission_mdp`.

## Rewards
The paper's ``b - p`` plus the record bonus (``record_bonus`` per e-fold beyond the best excess
rate so far) and the peak bonus (``peak_bonus`` per e-fold by which the shortfall from ``c_max``
shrinks against the best reading's; 0 by default).

## Episode end
*Terminated* when a reading reaches ``train_success_fraction`` (0.95, the mission's
``schedule.alignment_target``) of the episode's *true* aligned rate: the referee of training
knows the world, the state does not (with a biased ``c_max`` the target in the state's units
is ``fraction / (1 + b)``); *truncated* at ``benchmark.time_limit_s`` of simulated time, or
after ``stall_steps`` steps without progress (where the controller would hand over to its
fallback).

## Version history
* v0: first version (issue 10).
* v0 (issue 22): travel-limit starts, domain randomisation over tilt, aberration and the
  estimate's bias, episodes to the mission's 95 % of the true peak.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from ..controllers.config import SACMissionConfig
from ..controllers.mission_mdp import POSITION_CLIP, MissionObservation, apply_mission_action, mission_reward
from ..disturbances import DisturbanceConfig
from ..experiment.trials import draw_start
from ..orbit.config import orbit_period_estimate_s
from ..scenario import Scenario
from ..source.bench import Stage, cartesian, cylindrical
from ..source.coupling import WorldCoupling
from .base import AlignmentEnv

__all__ = ["FiberAlignMissionEnv", "KickModel", "draw_mission_start", "draw_limit_start"]


class KickModel:
    """The knocks a mission recalibration starts from: a mixture of the scenario's vibration events.

    Args:
        cfg: the MDP's training settings (``train_kicks`` and the fixed sigmas).
        disturbances: the scenario's mount and events.
        orbit_period_s: the orbit's period, to count eclipse exits (one per orbit) [s].

    Attributes:
        weights: the chance that a kick is of each kind (events per day, normalised).
        sigmas_um: each kind's knock sigmas ``(x, y, z)`` [um], shape ``(kinds, 3)``.
    """

    def __init__(self, cfg: SACMissionConfig, disturbances: DisturbanceConfig, orbit_period_s: float):
        per_day = [e.rate_per_day if e.trigger == "poisson" else e.probability * 86400.0 / orbit_period_s for e in disturbances.events]
        if cfg.train_kicks == "fixed" or sum(per_day) <= 0.0:
            lat, ax = cfg.train_kick_lateral_sigma_um, cfg.train_kick_axial_sigma_um
            self.weights, self.sigmas_um = np.ones(1), np.array([[lat, lat, ax]])
        else:
            self.weights = np.asarray(per_day, dtype=float) / sum(per_day)
            self.sigmas_um = np.array([[e.lateral_sigma_um, e.lateral_sigma_um, e.axial_sigma_um] for e in disturbances.events])

    @classmethod
    def of(cls, scenario: Scenario) -> KickModel:
        """The kick model of a scenario's ``sac_mission`` settings, disturbances and orbit."""
        return cls(scenario.controllers.sac_mission, scenario.disturbances, orbit_period_estimate_s(scenario.orbit))

    def draw(self, rng: np.random.Generator) -> np.ndarray:
        """One knock ``(dx, dy, dz)`` [um]: a kind, then its three normals."""
        k = int(rng.choice(len(self.weights), p=self.weights))
        return rng.normal(0.0, 1.0, 3) * self.sigmas_um[k]


def draw_mission_start(
    scenario: Scenario, difficulty: float, z0_um: float, rng: np.random.Generator, kicks: KickModel | None = None
) -> tuple[tuple[float, float, float], tuple[float, float, float], float]:
    """One training start: the fibre's ``(r, theta, z)``, the optimum's ``(dx, dy, dz)``, the rate factor.

    ``kicks`` defaults to :meth:`KickModel.of` the scenario (pass it to avoid recomputing it).
    """
    cfg, d = scenario.controllers.sac_mission, float(np.clip(difficulty, 0.0, 1.0))
    (r, th, z), (ox, oy, oz) = draw_start(scenario.benchmark.start, z0_um, rng)
    sx, sy = cartesian(d * cfg.train_shift_lateral_max_um * float(np.sqrt(rng.random())), float(rng.uniform(-np.pi, np.pi)))
    sz = d * cfg.train_shift_axial_max_um * float(rng.uniform(-1.0, 1.0))
    ox, oy, oz = ox + sx, oy + sy, oz + sz
    if rng.random() < d * cfg.train_kick_share:
        kx, ky, kz = (float(v) for v in (kicks or KickModel.of(scenario)).draw(rng))
        x, y, z = ox + kx, oy + ky, z0_um + oz + kz
    else:
        x, y = cartesian(r, th)
        x, y, z = x + sx, y + sy, z + sz
    r, th = cylindrical(float(x), float(y))
    rate = 1.0 - d * (1.0 - cfg.train_rate_min_fraction) * float(rng.random())
    return (float(r), float(th), float(z)), (float(ox), float(oy), float(oz)), rate


def draw_limit_start(
    stage: Stage, cfg: SACMissionConfig, z0_um: float, rng: np.random.Generator, kicks: KickModel
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """A start by a travel limit: the optimum within one full step of the lateral edge, the near or the far
    axial end (equally likely), the fibre a kick from it; returns the start ``(r, theta, z)`` and the offset."""
    kind = int(rng.integers(3))
    u = float(rng.random())
    if kind == 0:  # the lateral edge
        ox, oy = cartesian(stage.r_max_um - u * cfg.xy_step_max_um, float(rng.uniform(-np.pi, np.pi)))
        oz = 0.0
    else:
        ox = oy = 0.0
        z = stage.z_min_um + u * cfg.z_step_max_um if kind == 1 else stage.z_max_um - u * cfg.z_step_max_um
        oz = z - z0_um
    kx, ky, kz = (float(v) for v in kicks.draw(rng))
    r, th = cylindrical(float(ox) + kx, float(oy) + ky)
    return (float(r), float(th), z0_um + oz + kz), (float(ox), float(oy), float(oz))


class FiberAlignMissionEnv(AlignmentEnv):
    """The mission-grade fibre-alignment MDP (see the module docstring)."""

    section = "sac_mission"

    def __init__(self, scenario: Scenario | str | None = None, difficulty: float = 0.0):
        super().__init__(scenario)
        self.peak_source_rate_hz = self.bench.source_rate_hz
        self.noise_rate_hz = float(self.bench.detector.rate(0.0))
        self.success_fraction = self.cfg.train_success_fraction  # (the mission's 95 % by default)
        self.difficulty = float(difficulty)
        self.kicks = KickModel.of(self.scenario)
        self._worlds: list[WorldCoupling] | None = None  # drawn at the first reset (from its seed)
        self.true_max_rate_hz = self.bench.max_rate_hz
        self.obs = MissionObservation(self.cfg, self.bench.max_rate_hz, self.noise_rate_hz, self.bench.stage)
        n = self.obs.size
        self.observation_space = spaces.Box(-POSITION_CLIP, POSITION_CLIP, shape=(n,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)

    @property
    def target_rate_hz(self) -> float:
        """``train_success_fraction`` of this episode's true aligned rate (not of the state's biased ``c_max``)."""
        return self.success_fraction * self.true_max_rate_hz

    def _min_counts(self) -> int | None:
        return self.cfg.step_min_counts or None  # as the controller counts

    def _start(self, options: dict) -> None:
        """A start point, an optimum and a source rate at the current difficulty (``options["difficulty"]``)."""
        if "difficulty" in options:
            self.difficulty = float(options["difficulty"])
        rng, d, c = self.np_random, self.difficulty, self.cfg
        start, offset, rate = draw_mission_start(self.scenario, d, self.z0_um, rng, self.kicks)
        if rng.random() < d * c.train_limit_share:
            start, offset = draw_limit_start(self.bench.stage, c, self.z0_um, rng, self.kicks)
        self.bench.source_rate_hz = self.peak_source_rate_hz * rate
        self.bench.optimum_offset_um = offset
        # The world the state does not know: a lens, a tilt, the estimate's bias.
        self.bench.world, self.bench.tilt_rad = None, (0.0, 0.0)
        if d > 0 and rng.random() < d:
            lenses = self._lenses()
            self.bench.world = lenses[int(rng.integers(len(lenses)))]
            tx, ty = cartesian(d * c.train_tilt_max_mrad * 1e-3 * float(np.sqrt(rng.random())), float(rng.uniform(-np.pi, np.pi)))
            self.bench.tilt_rad = (float(tx), float(ty))
        bias = d * c.train_bias_max * float(rng.uniform(-1.0, 1.0))
        self.bench.position = self.bench.stage.clip(*start)
        self.true_max_rate_hz = self.bench.max_rate_hz
        self.obs = MissionObservation(c, self.true_max_rate_hz * (1.0 + bias), self.noise_rate_hz, self.bench.stage)

    def _lenses(self) -> list[WorldCoupling]:
        """The run's pool of aberrated lenses (drawn once, from the first episode's random stream)."""
        if self._worlds is None:
            c, rng = self.cfg, self.np_random
            m = c.train_aberration_max_waves
            self._worlds = [WorldCoupling(self.model.coupling, float(rng.uniform(0.0, m)), float(rng.uniform(-m, m))) for _ in range(c.train_worlds)]
        return self._worlds

    def _first_state(self) -> np.ndarray:
        return self.obs.reset(self.bench.position, self._rate)

    def _before_move(self) -> None:
        """The optimum drifts by a random walk of ``difficulty x train_drift_*_um`` per step."""
        c, d = self.cfg, self.difficulty
        if d > 0 and (c.train_drift_lateral_um > 0 or c.train_drift_axial_um > 0):
            kick = self.np_random.normal(0.0, 1.0, 3) * d * np.array([c.train_drift_lateral_um, c.train_drift_lateral_um, c.train_drift_axial_um])
            ox, oy, oz = (float(v) for v in np.add(self.bench.optimum_offset_um, kick))
            self.bench.optimum_offset_um = (ox, oy, oz)

    def _target(self, action: np.ndarray) -> tuple[float, float, float]:
        return apply_mission_action(self.cfg, self.bench.position, action)

    def _observe(self, previous_rate_hz: float) -> tuple[np.ndarray, float]:
        best_before = self.obs.best_rate_hz
        state = self.obs.push(self.bench.position, self._rate)
        return state, mission_reward(self.cfg, self.obs, self._rate, previous_rate_hz, best_before)

    def _stalled(self) -> bool:
        return self.obs.stalled

    def _info(self) -> dict:
        return {**super()._info(), "stalled": self.obs.stalled}
