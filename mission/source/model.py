"""The whole source as one object: crystal, coupling bench and detector, built from a scenario."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

from .bench import Bench, Stage
from .config import BenchConfig, FocuserConfig, SourceConfig
from .coupling import Coupling, FocusedMode, WorldCoupling
from .crystal import Crystal
from .detector import Detector

__all__ = ["SourceModel"]


def _focuser(cfg: FocuserConfig) -> FocusedMode:
    return FocusedMode(cfg.mode_field_diameter_um, cfg.focal_length_um, cfg.fibre_to_lens_um)


@dataclass(frozen=True)
class SourceModel:
    """The entangled-photon source and its coupling bench.

    Attributes:
        crystal: phase matching and brightness vs temperature.
        coupling: Gaussian-mode coupling vs fibre position.
        detector: counting at the output fibre.
        stage: the input fibre's stage.
        pair_rate_per_mW_hz: photons per second per mW entering the fibre mode at peak brightness.
        pump_power_mW: pump power [mW].
        world: the true coupling (tilt and aberration) of the scenario's bench; ``coupling`` is the
            ideal Gaussian design every controller's model uses.
        bench_config: the scenario's bench section (tilt, aberration: the world's state laws).
        pump_ageing_per_s, detector_change_per_s: the world's slow drifts of the pump power and of
            the detection efficiency, as relative rates [1/s] (unknown to the on-board estimate).
    """

    crystal: Crystal
    coupling: Coupling
    detector: Detector
    stage: Stage
    pair_rate_per_mW_hz: float
    pump_power_mW: float
    world: WorldCoupling | None = None
    bench_config: BenchConfig | None = field(default=None, compare=False)
    pump_ageing_per_s: float = 0.0
    detector_change_per_s: float = 0.0

    @classmethod
    def from_config(cls, source: SourceConfig, bench: BenchConfig) -> SourceModel:
        """Build the source from its scenario sections."""
        c = source.crystal
        crystal = Crystal(
            length_m=c.length_mm * 1e-3,
            period_um=c.poling_period_um,
            period_ref_C=c.period_reference_C,
            alpha_per_K=c.expansion_alpha_per_K,
            beta_per_K2=c.expansion_beta_per_K2,
            pump_nm=source.pump.wavelength_nm,
            filter_fwhm_nm=c.filter_fwhm_nm,
            pump_waist_um=c.pump_waist_um,
            signal_waist_um=c.signal_waist_um,
            idler_waist_um=c.idler_waist_um,
        )
        coupling = Coupling(_focuser(bench.input_fibre), _focuser(bench.output_fibre), wavelength_nm=2 * source.pump.wavelength_nm)
        d = source.detector
        detector = Detector(d.efficiency, d.dark_count_rate_hz, d.background_rate_hz, d.dead_time_us * 1e-6)
        s = bench.stage
        stage = Stage(s.r_max_um, s.z_min_um, s.z_max_um, s.speed_um_per_s, s.settle_s)
        ab = bench.aberration
        world = WorldCoupling(coupling, ab.spherical_waves, ab.astigmatism_waves)
        year_s = 365.25 * 86400.0
        return cls(
            crystal,
            coupling,
            detector,
            stage,
            source.pair_rate_per_mW_hz,
            source.pump.power_mW,
            world,
            bench,
            -source.pump.ageing_percent_per_year / 100.0 / year_s,
            d.efficiency_change_percent_per_year / 100.0 / year_s,
        )

    def world_rate_factor(self, t_s: float) -> float:
        """The world's drift of the registered signal by mission time ``t_s``: pump ageing x detector change (linear)."""
        return max(0.0, 1.0 + self.pump_ageing_per_s * t_s) * max(0.0, 1.0 + self.detector_change_per_s * t_s)

    @functools.cached_property
    def _tilt_law(self) -> tuple[float, float, float, float, float] | None:
        """``(static x, static y [rad], bending x, y [rad/K], 1 / lever arm [1/um])`` as plain floats (the engine's hot path)."""
        if self.bench_config is None:
            return None
        t = self.bench_config.tilt
        arm = t.knock_lever_arm_mm
        inv_arm = 0.0 if arm is None else 1.0 / (arm * 1e3)
        return (t.static_mrad[0] * 1e-3, t.static_mrad[1] * 1e-3, t.bending_urad_per_K[0] * 1e-6, t.bending_urad_per_K[1] * 1e-6, inv_arm)

    def tilt_rad(self, bench_C: float, reference_C: float, mount_um=(0.0, 0.0, 0.0)) -> tuple[float, float]:
        """The beam-to-fibre tilt [rad]: static + bending with the bench temperature + the mount's displacement / lever arm
        (a displacement along y turns the fibre about x; no lever arm: knocks do not tilt)."""
        law = self._tilt_law
        if law is None:
            return 0.0, 0.0
        sx, sy, bx, by, inv_arm = law
        d = bench_C - reference_C
        return sx + bx * d + float(mount_um[1]) * inv_arm, sy + by * d + float(mount_um[0]) * inv_arm

    def focus_shift_um(self, bench_C: float, reference_C: float) -> float:
        """The lens's axial focus shift with the bench temperature [um] (moves the optimum along z)."""
        if self.bench_config is None:
            return 0.0
        return self.bench_config.aberration.focus_shift_um_per_K * (bench_C - reference_C)

    @property
    def mismatched(self) -> bool:
        """Whether the scenario's bench differs from the ideal Gaussian one (tilt, aberration or focus shift)."""
        b = self.bench_config
        if b is None:
            return False
        t, a = b.tilt, b.aberration
        return bool(
            any(t.static_mrad)
            or any(t.bending_urad_per_K)
            or t.knock_lever_arm_mm is not None
            or a.spherical_waves
            or a.astigmatism_waves
            or a.focus_shift_um_per_K
        )

    def photon_rate_hz(self, temperature_C):
        """Photons per second entering the input fibre's mode at crystal temperature ``temperature_C``."""
        return self.photon_rate_for_brightness(self.crystal.brightness_rel(temperature_C))

    def photon_rate_for_brightness(self, brightness_rel):
        """Photons per second entering the input fibre's mode at a relative brightness."""
        return brightness_rel * self.pair_rate_per_mW_hz * self.pump_power_mW

    def benchmark_temperature_C(self, benchmark) -> float:
        """The crystal temperature of the alignment benchmark (its setting, or peak brightness)."""
        t = benchmark.crystal_temperature_C
        return self.crystal.peak_brightness_temperature_C() if t is None else t

    def bench(self, temperature_C: float, world: bool = False) -> Bench:
        """A fresh bench with the source at ``temperature_C`` and the stage at the nominal optimum.

        ``world``: the scenario's true coupling (tilt, aberration; the stage at its optimum, as aligned
        on the ground); otherwise the ideal Gaussian bench (the paper's). A bench without any
        mismatch is the Gaussian one either way (the same numbers).
        """
        rate = float(self.photon_rate_hz(temperature_C))
        use_world = world and self.mismatched
        bench = Bench(self.coupling, self.detector, self.stage, rate, world=self.world if use_world else None)
        if use_world and self.bench_config is not None:
            bench.tilt_rad = (self.bench_config.tilt.static_mrad[0] * 1e-3, self.bench_config.tilt.static_mrad[1] * 1e-3)
        bench.position = (0.0, 0.0, bench.z0_um)
        return bench
