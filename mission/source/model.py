"""The whole source as one object: crystal, coupling bench and detector, built from a scenario."""

from __future__ import annotations

from dataclasses import dataclass

from .bench import Bench, Stage
from .config import BenchConfig, FocuserConfig, SourceConfig
from .coupling import Coupling, FocusedMode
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
    """

    crystal: Crystal
    coupling: Coupling
    detector: Detector
    stage: Stage
    pair_rate_per_mW_hz: float
    pump_power_mW: float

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
        return cls(crystal, coupling, detector, stage, source.pair_rate_per_mW_hz, source.pump.power_mW)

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

    def bench(self, temperature_C: float) -> Bench:
        """A fresh bench with the source at ``temperature_C`` and the stage at the nominal optimum."""
        rate = float(self.photon_rate_hz(temperature_C))
        bench = Bench(self.coupling, self.detector, self.stage, rate)
        bench.position = (0.0, 0.0, self.coupling.optimum_z_um)
        return bench
