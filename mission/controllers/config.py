"""Scenario sections of the alignment controllers (frozen dataclasses only)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist
from typing import Literal

from ..errors import ScenarioError
from ..schema import spec

__all__ = ["CONTROLLER_NAMES", "OnboardConfig", "HAConfig", "SACConfig", "SACMissionConfig", "ModelBasedConfig", "SPSAConfig", "ControllersConfig"]

#: Every controller the registry (:mod:`mission.controllers.registry`) can build, in the order
#: reports list them; scenario validation and every command-line check ask this tuple.
CONTROLLER_NAMES = ("oracle", "ha", "sac", "sac_mission", "model", "spsa", "sac_mission_zero", "sac_alone")


@dataclass(frozen=True)
class HAConfig:
    """Settings of the heuristic; the paper gives the gate, the confidences and the 2/3 shrink.

    The rest are a lab's choices for this bench (lateral 1/e^2 tolerance ~30 um, axial ~mm,
    peak ~1.9e4 counts/s over ~600 counts/s of noise): see ``design/heuristic.md``.
    """

    verify_gate_s: float = spec(120.0, doc="longest verification gate at Z0 [s] (paper: up to 120 s)", gt=0, le=3600)
    verify_stop_counts: int = spec(
        200_000,
        doc="end the verification gate early at this many counts (raised to twice the background of a full gate, "
        "so that background alone always runs the whole gate)",
        ge=1,
    )
    verify_sigma: float = spec(3.0, doc="signal must exceed the expected background counts by this many standard deviations", gt=0)
    on_abort: Literal["stop", "restart"] = spec(
        "stop", doc="no signal at Z0: 'stop' (Note 2's text: terminate) or 'restart' (the flowchart: abort and start over)"
    )
    axial_step_um: float = spec(600.0, doc="initial axial step [um]", gt=0)
    axial_min_step_um: float = spec(50.0, doc="smallest axial step [um]", gt=0)
    radial_step_um: float = spec(12.0, doc="initial half-size of the radial square (centre to probe) [um]", gt=0)
    radial_min_step_um: float = spec(2.0, doc="smallest radial step [um]", gt=0)
    shrink_factor: float = spec(2 / 3, doc="step multiplier after an overshoot (paper: 2/3)", gt=0, lt=1)
    axial_confidence: float = spec(0.995, doc="one-sided confidence of an axial decision (paper: 99.5 %)", gt=0.5, lt=1)
    radial_confidence: float = spec(0.999, doc="one-sided confidence of a radial decision (paper: 99.9 %)", gt=0.5, lt=1)
    axial_min_gate_s: float = spec(31.0, doc="shortest axial measurement [s] (Methods: 'minimum time constraints'; 31 s = the paper's t_step)", ge=0)
    axial_gate_s: float = spec(60.0, doc="time limit of one axial measurement, counts gathered after an inconclusive look included [s]", gt=0)
    axial_better_min_counts: int = spec(5000, doc="counts an axial measurement needs to confirm an improvement; the gate stops when it has them", ge=1)
    axial_worse_min_counts: int = spec(500, doc="counts an axial measurement needs to call a position worse", ge=1)
    radial_min_gate_s: float = spec(31.0, doc="shortest radial measurement [s] (31 s = the paper's t_step)", ge=0)
    radial_gate_s: float = spec(60.0, doc="time limit of one radial measurement [s]", gt=0)
    radial_min_counts: int = spec(5000, doc="counts a radial probe must reach within its time limit to be accepted; the gate stops there", ge=1)
    worse_to_back: int = spec(2, doc="consecutive results without improvement that return to the last good point (paper: 2 or 3)", ge=2, le=3)
    failed_cycles_to_reinit: int = spec(3, doc="axial+radial cycles without improvement that re-initialise at Z0", ge=1)
    pseudo_count: float = spec(0.5, doc="added to both counts in W so that zero counts stay finite", gt=0)

    def validate(self, path: str = "controllers.ha") -> None:
        """Check the fields that bound each other (called by :func:`mission.schema.parse`)."""
        pairs = (
            ("axial_min_gate_s", "axial_gate_s"),
            ("radial_min_gate_s", "radial_gate_s"),
            ("axial_min_step_um", "axial_step_um"),
            ("radial_min_step_um", "radial_step_um"),
            ("axial_worse_min_counts", "axial_better_min_counts"),
        )
        for low, high in pairs:
            if getattr(self, low) > getattr(self, high):
                raise ScenarioError(f"{path}.{low}" if path else low, getattr(self, low), f"must be <= {high} = {getattr(self, high)!r}")

    @property
    def z_axial(self) -> float:
        """The one-sided normal threshold of the axial search (2.5758 at 99.5 %)."""
        return NormalDist().inv_cdf(self.axial_confidence)

    @property
    def z_radial(self) -> float:
        """The one-sided normal threshold of the radial search (3.0902 at 99.9 %)."""
        return NormalDist().inv_cdf(self.radial_confidence)


@dataclass(frozen=True)
class SACConfig:
    """The SAC agent, its MDP and its training (defaults: the paper's Table S1 where it has one)."""

    model_path: str = spec(
        "models/sac_leo.safetensors",
        doc="trained policy (weights only) used by the benchmark and the mission; "
        "a JSON file of the same name + .json describes it; a path that does not exist but names a "
        "shipped policy (sac_leo.safetensors) is the copy inside the package",
    )
    t_step_s: float = spec(31.0, doc="counting time of one MDP step [s] (Table S1: 31)", gt=0)
    r_step_max_um: float = spec(72.0, doc="largest radial step [um] (Table S1: 72)", gt=0)
    theta_step_max_rad: float = spec(math.pi, doc="largest angular step [rad] (Methods: pi)", gt=0)
    z_step_max_um: float = spec(563.0, doc="largest axial step [um] (Table S1: 563)", gt=0)
    observations: int = spec(5, doc="readings in the state (Table S1: 5, i.e. a 20-D state)", ge=1, le=64)
    bonus_levels: int = spec(20, doc="bonus list length l_bonus (Table S1: 20)", ge=1)
    success_bonus: float = spec(0.6, doc="reward per crossed bonus level b0 (Table S1: 0.6)", ge=0)
    step_penalty: float = spec(0.01, doc="penalty p per step (Methods: 'a small step penalty'; not in Table S1)", ge=0)
    r_scale_um: float = spec(100.0, doc="radius normalisation of the state [um]", gt=0)
    z_scale_um: float = spec(1000.0, doc="axial normalisation of the state, around Z0 [um]", gt=0)
    # Training (python -m mission.train); Table S1 where it gives a value.
    total_steps: int = spec(300_000, doc="training steps (Table S1: 12 000 000; the issue asks for <= 500 000)", ge=1, le=100_000_000)
    batch_size: int = spec(128, doc="minibatch size (Table S1: 128)", ge=1)
    learning_rate: float = spec(3e-4, doc="Adam learning rate (Table S1: 3e-4)", gt=0)
    gamma: float = spec(0.0003, doc="discount factor (Table S1 prints 0.0003; kept as printed, see DESIGN.md)", ge=0, le=1)
    buffer_size: int = spec(300_000, doc="replay buffer transitions", ge=1)
    learning_starts: int = spec(1000, doc="random steps before learning", ge=0)
    train_freq: int = spec(1, doc="environment steps between updates", ge=1)
    gradient_steps: int = spec(1, doc="gradient steps per update", ge=1)
    tau: float = spec(0.005, doc="target-network Polyak coefficient (SB3 default)", gt=0, le=1)
    hidden_units: int = spec(256, doc="units of each of the two hidden layers (Methods: 2 x 256 ReLU)", ge=1)
    # Training distribution (domain randomisation), null = the benchmark's own. Widening it was
    # tried for mission robustness (optimum to 25-35 um / +-600-700 um): within 150 k steps the
    # held-out AUC peaked at 0.84-0.90 instead of 0.955 and then fell, so the default is null.
    train_start_lateral_max_um: float | None = spec(None, doc="training: radius of the fibre's start disc [um]; null = benchmark.start's", ge=0)
    train_start_axial_max_um: float | None = spec(None, doc="training: half-width of the fibre's start range around Z0 [um]; null = benchmark.start's", ge=0)
    train_optimum_lateral_max_um: float | None = spec(None, doc="training: radius of the optimum's displacement disc [um]; null = benchmark.start's", ge=0)
    train_optimum_axial_max_um: float | None = spec(None, doc="training: half-width of the optimum's axial displacement [um]; null = benchmark.start's", ge=0)
    eval_every_steps: int = spec(20_000, doc="evaluate the AUC on held-out start points every N steps", ge=1)
    eval_trials: int = spec(100, doc="held-out start points of each evaluation", ge=1)


@dataclass(frozen=True)
class SACMissionConfig:
    """The mission-grade SAC agent: a translation-invariant MDP, a wider training set, a model-based fallback.

    See ``design/sac_mission.md``. The state holds no absolute position: positions are taken
    relative to the best point seen, count rates relative to the ``c_max`` the crystal
    temperature predicts, so that the policy cannot learn where the optimum usually is.
    """

    model_path: str = spec("models/sac_mission_leo.safetensors", doc="trained policy (weights only, + .json) of sac_mission")
    t_step_s: float = spec(
        5.0,
        doc="counting time of one MDP step [s]: 5 s holds ~1e5 counts at the peak (0.3 % shot noise; Table S1's 31 s is the paper's, kept by controllers.sac)",
        gt=0,
    )
    # 30 000: 0.6 % shot noise, below the ~1 % steps the last few per cent to the mission's 95 % are made of.
    step_min_counts: int = spec(
        30_000,
        doc="a step's count ends once it holds this many counts, at most t_step_s (0: always t_step_s): near the peak a ~1.6 s gate at 0.6 % shot noise",
        ge=0,
    )
    xy_step_max_um: float = spec(40.0, doc="largest step along x and along y [um] (Cartesian, so no axis is special)", gt=0)
    z_step_max_um: float = spec(563.0, doc="largest axial step [um] (Table S1: 563)", gt=0)
    observations: int = spec(5, doc="readings in the state (6 numbers each, + 2 summary numbers)", ge=2, le=64)
    travel_limits: bool = spec(
        True,
        doc="the state also holds the stage's distances to its travel limits (lateral edge, near and far axial end; known on board), 3 more summary numbers",
    )
    xy_scale_um: float = spec(50.0, doc="lateral normalisation of positions relative to the best point [um]", gt=0)
    z_scale_um: float = spec(1000.0, doc="axial normalisation of positions relative to the best point [um]", gt=0)
    log_floor: float = spec(1e-4, doc="floor of the log-count feature: excess rate over noise as a share of c_max", gt=0, lt=1)
    bonus_levels: int = spec(20, doc="bonus list length l_bonus of the paper's reward (Table S1: 20)", ge=1)
    success_bonus: float = spec(0.6, doc="reward per crossed bonus level b0 (Table S1: 0.6)", ge=0)
    step_penalty: float = spec(0.01, doc="penalty p per step (as controllers.sac)", ge=0)
    record_bonus: float = spec(
        0.1, doc="reward per e-fold by which a reading beats the best excess rate so far (shaping where the paper's bonus is silent: far from the peak)", ge=0
    )
    peak_bonus: float = spec(
        0.5,
        doc="reward per e-fold by which a reading's shortfall from c_max beats the best one's "
        "(floored at 1 % of c_max): a signal near the peak, where the paper's bonus is silent",
        ge=0,
    )
    stall_steps: int = spec(20, doc="fallback: steps without progress after which the window is handed on", ge=1, le=10_000)
    progress_fraction: float = spec(0.01, doc="progress = the best rate seen rises by this share of c_max", gt=0, lt=1)
    peak_fraction: float = spec(
        0.85, doc="near the peak: the best rate seen has reached this share of c_max (the hybrid's hand-over to the model; on_stall: model only)", gt=0, le=1
    )
    peak_stall_steps: int = spec(
        3, doc="near the peak, steps without progress after which the model takes over (on_stall: model only; the HA would restart from Z0)", ge=1, le=10_000
    )
    on_stall: Literal["ha", "model", "stop"] = spec(
        "model",
        doc="after stall_steps without progress, from the best point seen: 'ha' hands the window to the heuristic, "
        "'model' to the model-based controller (with the policy's readings), 'stop' gives it back",
    )
    # Training (python -m mission.rl.train_mission); Table S1 where it gives a value.
    total_steps: int = spec(150_000, doc="training steps (the issue allows <= 500 000)", ge=1, le=100_000_000)
    batch_size: int = spec(128, doc="minibatch size (Table S1: 128)", ge=1)
    learning_rate: float = spec(3e-4, doc="Adam learning rate (Table S1: 3e-4)", gt=0)
    gamma: float = spec(0.0003, doc="discount factor (Table S1 as printed; see design/sac_training.md)", ge=0, le=1)
    buffer_size: int = spec(300_000, doc="replay buffer transitions", ge=1)
    learning_starts: int = spec(1000, doc="random steps before learning", ge=0)
    tau: float = spec(0.005, doc="target-network Polyak coefficient (SB3 default)", gt=0, le=1)
    hidden_units: int = spec(256, doc="units of each of the two hidden layers (Methods: 2 x 256 ReLU)", ge=1)
    curriculum_steps: int = spec(40_000, doc="steps over which the training set widens from the benchmark's to the mission's", ge=1)
    train_shift_lateral_max_um: float = spec(
        60.0, doc="mission set: start and optimum shifted together, uniformly over a disc of this radius [um] (the state must not care)", ge=0
    )
    train_shift_axial_max_um: float = spec(900.0, doc="mission set: half-width of that common axial shift [um]", ge=0)
    train_kicks: Literal["events", "fixed"] = spec(
        "events",
        doc="mission set: a kick is one of the scenario's vibration events, each kind as often as it happens; 'fixed': normal with the train_kick_* sigmas",
    )
    train_kick_lateral_sigma_um: float = spec(
        15.0,
        doc="mission set: start = optimum + a kick of this lateral sigma per axis [um] (train_kicks: fixed; the largest default event, thruster_firing)",
        ge=0,
    )
    train_kick_axial_sigma_um: float = spec(400.0, doc="mission set: axial sigma of that kick [um] (train_kicks: fixed; thruster_firing)", ge=0)
    train_kick_share: float = spec(
        0.5, doc="mission set: share of episodes that start from a kick off the optimum (the rest: the benchmark's start offsets)", ge=0, le=1
    )
    train_rate_min_fraction: float = spec(
        0.5, doc="mission set: the source rate is drawn in [this, 1] x the peak (crystal temperature off its optimum)", gt=0, le=1
    )
    train_drift_lateral_um: float = spec(0.5, doc="mission set: random-walk drift of the optimum per step, per lateral axis [um]", ge=0)
    train_drift_axial_um: float = spec(5.0, doc="mission set: random-walk drift of the optimum per step, axially [um]", ge=0)
    train_success_fraction: float = spec(
        0.95,
        doc="training episodes end at a reading of this share of the true peak rate (the mission's schedule.alignment_target; the benchmark's is 90 %)",
        gt=0,
        le=1,
    )
    train_limit_share: float = spec(
        0.15,
        doc="mission set: share of episodes whose optimum lies within one axial step of a "
        "travel limit (the lateral edge or either axial end), the start knocked from it",
        ge=0,
        le=1,
    )
    train_tilt_max_mrad: float = spec(
        3.0,
        doc="mission set (domain randomisation): a static beam-to-fibre tilt drawn uniformly "
        "over a disc of this radius per episode [mrad] (mismatch_strong: 3.4)",
        ge=0,
        le=50,
    )
    train_aberration_max_waves: float = spec(
        0.08,
        doc="mission set: spherical aberration drawn in [0, this] and astigmatism "
        "in [-this, this] [waves], from a pool of train_worlds lenses (mismatch_strong: "
        "0.08 / 0.06)",
        ge=0,
        le=0.5,
    )
    train_worlds: int = spec(
        6, doc="mission set: the pool of aberrated lenses drawn once per run (each costs a few seconds to tabulate); episodes pick one", ge=1, le=64
    )
    train_bias_max: float = spec(
        0.10,
        doc="mission set: the c_max the state is scaled by is the true one x (1 + b), b uniform "
        "in [-this, this] (the on-board estimate's error; issue 22's +10 %)",
        ge=0,
        lt=1,
    )
    eval_every_steps: int = spec(10_000, doc="evaluate the AUC on held-out start points every N steps", ge=1)
    eval_trials: int = spec(60, doc="held-out start points of each evaluation (each set: benchmark and mission)", ge=1)


@dataclass(frozen=True)
class ModelBasedConfig:
    """Settings of the model-based controller (defaults: ``design/model_based.md``)."""

    prior_lateral_sigma_um: float = spec(30.0, doc="prior spread of the optimum around the stage axis [um] (~ the 1/e^2 lateral tolerance)", gt=0)
    prior_axial_sigma_um: float = spec(300.0, doc="prior spread of the optimum around Z0 [um] (~ the optics' Z0 uncertainty)", gt=0)
    amplitude_sigma: float = spec(0.1, doc="prior relative uncertainty of the peak rate c_max - noise", gt=0)
    probe_sigma_um: float = spec(0.5, doc="position precision one flank probe should give; sets its gate [um]", gt=0)
    min_gate_s: float = spec(0.01, doc="shortest probe gate [s]", gt=0)
    max_gate_s: float = spec(2.0, doc="longest probe gate [s]", gt=0)
    axial_probe_sigma_um: float = spec(20.0, doc="z0 precision one axial probe should give; sets its gate [um]", gt=0)
    verify_counts: int = spec(1000, doc="counts expected at the target rate in the check at the estimate", ge=1)
    rechecks: int = spec(2, doc="repeat a failed check this often while the fit still predicts the target there", ge=0, le=10)
    detect_sigma: float = spec(5.0, doc="excess over noise, in standard deviations, that counts as signal", gt=0)
    search_gate_s: float = spec(0.05, doc="gate of a coarse-search point [s]", gt=0)
    search_spacing_fraction: float = spec(1.0, doc="coarse-search grid spacing, in 1/e^2 lateral tolerances", gt=0, le=2)
    lateral_settled_um: float = spec(1.5, doc="lateral posterior sigma below which a failed check means the axis is off [um]", gt=0)
    fit_starts: int = spec(4, doc="at most this many starting points of the likelihood maximisation", ge=1, le=20)

    def validate(self, path: str) -> None:
        """Reject a gate range that is empty (called by :func:`mission.schema.parse`)."""
        if self.min_gate_s > self.max_gate_s:
            raise ScenarioError(f"{path}.min_gate_s" if path else "min_gate_s", self.min_gate_s, f"must not exceed max_gate_s = {self.max_gate_s:g}")


@dataclass(frozen=True)
class SPSAConfig:
    """Settings of the SPSA controller (defaults: ``design/model_based.md``, "SPSA")."""

    a: float = spec(4.0, doc="step gain a (in scaled units per unit of log rate)", gt=0)
    c: float = spec(0.5, doc="perturbation gain c (in scaled units)", gt=0)
    stability_A: float = spec(10.0, doc="stability constant A (Spall: ~10 % of the iterations)", ge=0)
    alpha: float = spec(0.602, doc="step-gain exponent (Spall's practical value)", gt=0, le=1)
    gamma: float = spec(0.101, doc="perturbation-gain exponent (Spall's practical value)", gt=0, le=1)
    lateral_scale_um: float = spec(10.0, doc="one scaled unit along x and y [um] (~1/3 of the 1/e^2 lateral tolerance)", gt=0)
    axial_scale_um: float = spec(100.0, doc="one scaled unit along z [um] (the 90 % axial tolerance is ~600 um)", gt=0)
    gate_s: float = spec(0.1, doc="gate of every count [s] (~1e3 counts near the peak)", gt=0)
    max_step: float = spec(3.0, doc="largest step per axis and iteration (scaled units)", gt=0)
    iterations_per_restart: int = spec(100, doc="iterations before returning to the best point and restarting the gains", ge=1)
    floor_fraction: float = spec(0.05, doc="floor of the noise-subtracted rate, as a share of the noise rate", gt=0)


@dataclass(frozen=True)
class ControllersConfig:
    """Settings of each alignment controller."""

    ha: HAConfig = spec(doc="the heuristic algorithm (paper, Supplementary Note 2)", factory=HAConfig)
    sac: SACConfig = spec(doc="the SAC agent, its MDP and its training (paper, Methods and Table S1)", factory=SACConfig)
    sac_mission: SACMissionConfig = spec(doc="the mission-grade SAC agent (relative state, model-based fallback)", factory=SACMissionConfig)
    model: ModelBasedConfig = spec(doc="the model-based controller (Poisson MLE of the coupling peak)", factory=ModelBasedConfig)
    spsa: SPSAConfig = spec(doc="the SPSA optimiser (Spall 1998)", factory=SPSAConfig)


@dataclass(frozen=True)
class OnboardConfig:
    """What the flight software knows: the on-board peak-rate estimate, the noise it measured, the local-peak rule.

    Controllers, the monitor, the scheduler and the success rule read only this knowledge, the counts
    and the stage positions; the simulator's truth is the oracle's alone. Design and assumptions:
    ``design/onboard_knowledge.md``.
    """

    peak_rate_bias: float = spec(
        0.0,
        doc="initial relative error of the on-board peak-rate estimate: it starts at (1 + bias) x the true aligned count rate (0.10: 10 % too bright)",
        gt=-0.9,
        le=2,
    )
    calibration_temperature_error_C: float = spec(
        0.0,
        doc="error of the ground calibration's brightness-vs-temperature curve: the curve the satellite carries is "
        "the true one shifted by this [C] (assumption: a 0.02 K thermometer calibration)",
        ge=-10,
        le=10,
    )
    noise_gate_s: float = spec(
        30.0,
        doc="shutter count of dark + background, at the start and at each recalibration request [s] (the noise rate's statistical error is sqrt(N) / gate)",
        gt=0,
        le=3600,
    )
    local_peak_stall_s: float | None = spec(
        900.0,
        doc="the local-peak rule: after this long [s of a controller's work] without progress, or when it gives "
        "up, the referee checks the best point and its neighbours and may accept it as aligned; null = "
        "no rule",
        gt=0,
    )
    local_peak_progress: float = spec(0.01, doc="the local-peak rule: progress = a reading beats the best by this share of the estimate", gt=0, lt=1)
    local_peak_min_counts: int = spec(1000, doc="the local-peak rule: readings with fewer counts do not count as a best (3 % shot noise at 1000)", ge=1)
    local_peak_confirm_counts: int = spec(
        100_000,
        doc="the local-peak rule: counts of the referee's confirmation at the best point, which becomes the estimate (0.3 % shot noise: ~5 s at the leo peak)",
        ge=1,
    )
    # A point at 90 % of the peak, off it obliquely (lateral and axial at once), has a best neighbour only ~4.4 %
    # better on leo (Episode._confirm_best); 10^5 counts here and at the best point resolve 1.3 % at 3 sigma, 10^4
    # resolved 3.5 % and accepted such points as peaks (tests/controllers/test_onboard.py).
    local_peak_neighbour_counts: int = spec(
        100_000, doc="the local-peak rule: counts at each of the ten neighbours of the best point (10^5: a 1.3 % gain at 3 sigma)", ge=1
    )
    local_peak_floor: float = spec(
        0.8,
        doc="the local-peak rule: a confirmed best below this share of the estimate is "
        "not accepted (the fibre is more likely lost than the estimate 20 % wrong)",
        gt=0,
        le=1,
    )
