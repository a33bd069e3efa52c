"""Scenario sections of the source and the bench, with defaults and their sources."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ScenarioError
from ..schema import spec

__all__ = ["CrystalConfig", "PumpConfig", "DetectorConfig", "SourceConfig", "FocuserConfig", "StageConfig", "BenchConfig", "TiltConfig", "AberrationConfig"]


@dataclass(frozen=True)
class CrystalConfig:
    """The PPLN crystal (paper, Supplementary Note 1; DESIGN.md "The source")."""

    length_mm: float = spec(10.0, doc="crystal length [mm] (paper: 10 mm)", gt=0, le=100)
    poling_period_um: float = spec(19.388, doc="poling period at the reference temperature [um] (paper: 19.388)", gt=1, lt=100)
    period_reference_C: float = spec(25.0, doc="temperature at which the poling period is given [C]", ge=-100, le=300)
    expansion_alpha_per_K: float = spec(1.54e-5, doc="linear thermal expansion of the poling period [1/K]", ge=0, lt=1e-3)
    expansion_beta_per_K2: float = spec(5.3e-9, doc="quadratic thermal expansion of the poling period [1/K^2]", ge=0, lt=1e-5)
    filter_fwhm_nm: float | None = spec(None, doc="optional rectangular band-pass filter width centred on 2x the pump [nm]; null = none", gt=0)
    pump_waist_um: float | None = spec(
        35.4,
        doc="pump 1/e^2 intensity radius at the crystal's centre [um]; null (with the two collection "
        "waists) = the plane-wave limit. Default: equal focusing xi = L/(k w^2) = 0.46 with 50-um collection",
        gt=1,
        le=10_000,
    )
    signal_waist_um: float | None = spec(
        50.0, doc="signal collection mode (the fibre's mode imaged into the crystal), 1/e^2 radius at the crystal's centre [um]", gt=1, le=10_000
    )
    idler_waist_um: float | None = spec(50.0, doc="idler collection mode, 1/e^2 radius at the crystal's centre [um]", gt=1, le=10_000)

    def validate(self, path: str) -> None:
        """The collection geometry is all three waists or none."""
        waists = {"pump_waist_um": self.pump_waist_um, "signal_waist_um": self.signal_waist_um, "idler_waist_um": self.idler_waist_um}
        given = [k for k, v in waists.items() if v is not None]
        if given and len(given) < 3:
            missing = next(k for k, v in waists.items() if v is None)
            raise ScenarioError(
                f"{path}.{missing}" if path else missing, None, "give all three waists (pump, signal, idler) or set all three to null for the plane-wave limit"
            )


@dataclass(frozen=True)
class PumpConfig:
    """The CW pump laser."""

    wavelength_nm: float = spec(775.0, doc="pump wavelength [nm] (paper: 775 nm)", gt=300, lt=1200)
    power_mW: float = spec(0.2, doc="pump power at the crystal [mW] (attenuated for alignment)", gt=0, le=1000)
    ageing_percent_per_year: float = spec(
        0.0,
        doc="world: loss of pump power per year of mission [%/year], unknown to the on-board estimate (0: none; leo "
        "assumes 2 %/year, the order of SHG-pumped and diode lasers' output decline at constant current)",
        ge=0,
        le=100,
    )


@dataclass(frozen=True)
class DetectorConfig:
    """The single-photon detector at the output fibre.

    Defaults are typical figures of a free-running InGaAs/InP SPAD at 1550 nm (e.g. the
    ID Quantique ID Qube NIR free-running class: 10 % efficiency setting, dark counts of a few
    hundred per second, dead time set in the microseconds); check them against your part.
    """

    part: str = spec("free-running InGaAs SPAD, ID Qube NIR FR class (typical)", doc="the part the numbers come from")
    efficiency: float = spec(0.10, doc="detection efficiency (0-1]", gt=0, le=1)
    dark_count_rate_hz: float = spec(500.0, doc="dark count rate [1/s]", ge=0, le=1e7)
    background_rate_hz: float = spec(100.0, doc="stray light / pump leakage count rate [1/s]", ge=0, le=1e7)
    dead_time_us: float = spec(5.0, doc="non-paralysable dead time [us]", ge=0, le=1e4)
    efficiency_change_percent_per_year: float = spec(
        0.0,
        doc="world: relative change of the detection efficiency per year of mission [%/year] (negative: it falls), "
        "unknown to the on-board estimate (leo assumes -1 %/year: radiation damage of the avalanche diode)",
        ge=-100,
        le=100,
    )


@dataclass(frozen=True)
class SourceConfig:
    """The entangled-photon source: crystal, pump, detector and absolute brightness."""

    crystal: CrystalConfig = spec(doc="the nonlinear crystal", factory=CrystalConfig)
    pump: PumpConfig = spec(doc="the pump laser", factory=PumpConfig)
    detector: DetectorConfig = spec(doc="the detector", factory=DetectorConfig)
    pair_rate_per_mW_hz: float = spec(
        1.0e6,
        doc="photons per second per mW of pump entering the input fibre's mode at peak brightness [1/(s mW)] (order of bulk type-0 sources)",
        gt=0,
        le=1e12,
    )


@dataclass(frozen=True)
class FocuserConfig:
    """A single-mode fibre behind a thin-lens focuser (a GRIN or ball micro-lens).

    Defaults: SMF-28 at 1550 nm, mode-field diameter 10.4 um (Corning SMF-28 Ultra datasheet,
    10.4 +/- 0.5 um), and a 260 um micro-lens placed so that two such focusers put matched
    waists of ~21 um at a lens separation of ~1580 um (the paper's Z0).
    """

    mode_field_diameter_um: float = spec(10.4, doc="fibre mode-field diameter at the signal wavelength [um]", gt=0.5, lt=100)
    focal_length_um: float = spec(260.0, doc="focuser focal length [um]", gt=0)
    fibre_to_lens_um: float = spec(291.2, doc="fibre tip to lens distance [um]", gt=0)

    def validate(self, path: str) -> None:
        if self.fibre_to_lens_um <= self.focal_length_um:
            raise ScenarioError(
                f"{path}.fibre_to_lens_um",
                self.fibre_to_lens_um,
                f"must exceed focal_length_um={self.focal_length_um:g} so that the lens forms a real waist",
            )


@dataclass(frozen=True)
class StageConfig:
    """The input fibre's stage (piezo inertia actuators, closed-loop)."""

    r_max_um: float = spec(500.0, doc="lateral travel radius [um] (a fibre stage travels millimetres at most)", gt=0, le=10_000)
    z_min_um: float = spec(200.0, doc="smallest lens separation [um]", ge=0)
    z_max_um: float = spec(4000.0, doc="largest lens separation [um]", gt=0)
    speed_um_per_s: float = spec(50.0, doc="speed of each axis [um/s]", gt=0)
    settle_s: float = spec(0.5, doc="settling time after each move [s]", ge=0)

    def validate(self, path: str) -> None:
        if self.z_max_um <= self.z_min_um:
            raise ScenarioError(f"{path}.z_max_um", self.z_max_um, f"must exceed z_min_um={self.z_min_um:g}")


@dataclass(frozen=True)
class TiltConfig:
    """World: the angle between the focused beam and the output fibre's mode (no controller models it).

    Tilt lowers the peak coupling (Joyce & DeLoach 1984; :func:`mission.source.coupling.tilt_overlap`)
    and the XYZ stage cannot undo it. Defaults 0: the paper's ideal bench. Assumptions of leo and
    mismatch_strong: ``design/onboard_knowledge.md``.
    """

    static_mrad: tuple[float, float] = spec((0.0, 0.0), doc="tilt left after assembly, about x and y [mrad]", ge=-50, le=50)
    bending_urad_per_K: tuple[float, float] = spec(
        (0.0, 0.0),
        doc="tilt per kelvin of bench temperature away from thermal.bench.reference_C, about x and y: the "
        "bench bending (bimetal-like) with temperature [urad/K]",
        ge=-1e4,
        le=1e4,
    )
    knock_lever_arm_mm: float | None = spec(
        None,
        doc="a displacement d of the mount (creep and knocks) also tilts the fibre by d / this lever arm "
        "[mm]; null = knocks do not tilt; at least 1 mm (the small-angle law d / arm; a fibre ferrule alone "
        "is 2.5 mm across)",
        ge=1,
        le=1e4,
    )


@dataclass(frozen=True)
class AberrationConfig:
    """World: the coupling lens's aberrations, in waves at the beam's 1/e^2 radius in the lens.

    The focal field is then not the Gaussian every controller's model assumes; its overlap with the
    output mode is computed numerically and tabulated
    (:class:`mission.source.coupling.AberrationTable`). Defaults 0: the paper's ideal bench.
    """

    spherical_waves: float = spec(0.0, doc="primary spherical aberration W040 [waves] (lambda/14 rms is Marechal's 'diffraction limited')", ge=-2, le=2)
    astigmatism_waves: float = spec(0.0, doc="astigmatism W22 (ux^2 - uy^2) [waves]", ge=-2, le=2)
    focus_shift_um_per_K: float = spec(
        0.0,
        doc="axial shift of the lens's focus per kelvin of bench temperature away from thermal.bench.reference_C (thermo-optic change of the lens) [um/K]",
        ge=-1e3,
        le=1e3,
    )


@dataclass(frozen=True)
class BenchConfig:
    """The fibre-to-fibre coupling bench (paper, Methods: input fibre actuated in Z and XY)."""

    input_fibre: FocuserConfig = spec(doc="the actuated input fibre's focuser", factory=FocuserConfig)
    output_fibre: FocuserConfig = spec(doc="the fixed output fibre's focuser", factory=FocuserConfig)
    stage: StageConfig = spec(doc="the input fibre's stage", factory=StageConfig)
    tilt: TiltConfig = spec(doc="world: beam-to-fibre tilt (static, bending with temperature, knocks)", factory=TiltConfig)
    aberration: AberrationConfig = spec(doc="world: the coupling lens's aberrations", factory=AberrationConfig)
