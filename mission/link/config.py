"""The downlink's scenario section (``link:``): transmitter, atmosphere, ground receivers, on-board detector.

Defaults are a Micius-class link (300 mm transmit telescopes, metre-class ground telescopes)
flying this project's source (775 nm pump, degenerate pairs at 1550 nm). Every number that
describes hardware is an assumption unless its doc names a source; ``scenarios/micius_dual.yaml``
states its own. Per-station overrides go in ``link.stations`` by station name.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Literal

from ..errors import ScenarioError
from ..qkd.config import QkdConfig
from ..schema import spec

__all__ = ["TransmitterConfig", "AtmosphereConfig", "ReceiverConfig", "StationLinkConfig", "OnboardDetectorConfig", "LinkConfig"]


@dataclass(frozen=True)
class TransmitterConfig:
    """The satellite's transmit telescope (one per downlinked photon; both alike in dual downlink)."""

    aperture_m: float = spec(
        0.3,
        doc="clear aperture diameter [m] (Micius: 300 mm, Yin et al. Science 2017); at least 1 mm (the Gaussian far-field law needs w >> lambda)",
        ge=1e-3,
        le=5,
    )
    waist_m: float | None = spec(
        None,
        doc="1/e^2 intensity radius of the Gaussian beam at the aperture [m]; null = aperture radius / 1.12, the "
        "most on-axis far-field intensity (Klein & Degnan, Appl. Opt. 13, 2134 (1974)); at least 1 mm",
        ge=1e-3,
        le=5,
    )
    optics_efficiency: float = spec(0.8, doc="transmit optics and fibre-to-telescope transmission (assumed)", gt=0, le=1)
    pointing_jitter_urad: float = spec(1.0, doc="rms pointing jitter per axis [urad] (assumed)", ge=0, le=1000)
    pointing_bias_urad: float = spec(0.0, doc="constant pointing error [urad]", ge=0, le=1000)


@dataclass(frozen=True)
class AtmosphereConfig:
    """Clear-sky transmission: the zenith value raised to the air mass (Kasten & Young 1989)."""

    zenith_transmittance: float | None = spec(
        None,
        doc="zenith transmittance at the link wavelength and station height; null = Rayleigh (Hansen & Travis "
        "1974) + Angstrom aerosol law at each station's altitude (mission.link.atmosphere)",
        gt=0,
        le=1,
    )
    angstrom_beta: float = spec(0.1, doc="Angstrom turbidity coefficient (aerosol optical depth at 1 um, sea level; 0.1 = clear)", ge=0, le=2)
    angstrom_alpha: float = spec(1.3, doc="Angstrom exponent (1.3: Angstrom's mean continental value)", ge=0, le=4)
    aerosol_scale_height_km: float = spec(1.2, doc="aerosol scale height [km] (boundary-layer aerosol)", gt=0, le=20)


@dataclass(frozen=True)
class ReceiverConfig:
    """A ground station's receiver: telescope, optics, detectors and what they let in (the default for every station)."""

    aperture_m: float = spec(1.0, doc="telescope aperture diameter [m]", gt=0, le=20)
    optics_efficiency: float = spec(0.5, doc="telescope to detector transmission, analysis optics included", gt=0, le=1)
    detector_efficiency: float = spec(0.7, doc="detection efficiency at the link wavelength (SNSPD class, assumed)", gt=0, le=1)
    dark_count_hz: float = spec(100.0, doc="dark counts of the receiver's detectors together [1/s]", ge=0, le=1e8)
    detectors: int = spec(4, doc="detectors sharing the counts (passive BBM92: 2 bases x 2 outcomes)", ge=1, le=64)
    dead_time_ns: float = spec(50.0, doc="non-paralysable dead time of each detector [ns]", ge=0, le=1e6)
    timing_jitter_ps: float = spec(100.0, doc="FWHM timing jitter of detector and time tagger [ps]", ge=0, le=1e6)
    fov_urad: float = spec(100.0, doc="full field of view of the detectors on the sky [urad]", gt=0, le=1e5)
    filter_nm: float = spec(1.0, doc="spectral filter bandwidth [nm]", gt=0, le=1000)
    night_sky_W_m2_sr_nm: float | None = spec(
        None, doc="zenith sky radiance on a moonless night [W m^-2 sr^-1 nm^-1]; null = per-wavelength default (mission.link.background)", ge=0
    )
    day_sky_W_m2_sr_nm: float | None = spec(None, doc="clear daytime sky radiance [W m^-2 sr^-1 nm^-1]; null = per-wavelength default", ge=0)


@dataclass(frozen=True)
class StationLinkConfig:
    """One station's receiver where it differs from ``link.receiver`` (null fields keep the default)."""

    name: str = spec(doc="the station's name, as in stations[].name")
    aperture_m: float | None = spec(None, doc="telescope aperture diameter [m]", gt=0, le=20)
    optics_efficiency: float | None = spec(None, doc="telescope to detector transmission", gt=0, le=1)
    detector_efficiency: float | None = spec(None, doc="detection efficiency", gt=0, le=1)
    dark_count_hz: float | None = spec(None, doc="dark counts of the receiver's detectors together [1/s]", ge=0, le=1e8)
    timing_jitter_ps: float | None = spec(None, doc="FWHM timing jitter [ps]", ge=0, le=1e6)
    fov_urad: float | None = spec(None, doc="full field of view [urad]", gt=0, le=1e5)
    filter_nm: float | None = spec(None, doc="spectral filter bandwidth [nm]", gt=0, le=1000)
    night_sky_W_m2_sr_nm: float | None = spec(None, doc="moonless night sky radiance [W m^-2 sr^-1 nm^-1]", ge=0)
    day_sky_W_m2_sr_nm: float | None = spec(None, doc="clear daytime sky radiance [W m^-2 sr^-1 nm^-1]", ge=0)
    zenith_transmittance: float | None = spec(None, doc="zenith transmittance above this station", gt=0, le=1)


@dataclass(frozen=True)
class OnboardDetectorConfig:
    """The on-board detector of the single downlink (the photon that stays on the satellite)."""

    efficiency: float = spec(0.2, doc="on-board detection efficiency, analysis optics included (InGaAs SPAD, assumed)", gt=0, le=1)
    dark_count_hz: float = spec(500.0, doc="dark counts of the on-board detectors together [1/s]", ge=0, le=1e8)
    detectors: int = spec(4, doc="detectors sharing the counts", ge=1, le=64)
    dead_time_ns: float = spec(1000.0, doc="non-paralysable dead time of each detector [ns]", ge=0, le=1e6)
    timing_jitter_ps: float = spec(200.0, doc="FWHM timing jitter [ps]", ge=0, le=1e6)


@dataclass(frozen=True)
class LinkConfig:
    """The quantum downlink and the key made over it (``link:``)."""

    mode: Literal["single", "dual"] = spec(
        "single",
        doc="single: one photon detected on board, one downlinked to the highest station in view; dual: one "
        "photon to each of two stations in view at once (Micius 2020)",
    )
    dual_stations: tuple[str, ...] = spec((), doc="the two stations of the dual downlink; empty = the first two stations")
    wavelength_nm: float | None = spec(None, doc="downlinked photons' wavelength [nm]; null = twice the pump's (degenerate SPDC)", gt=300, lt=5000)
    transmitter: TransmitterConfig = spec(doc="the transmit telescope", factory=TransmitterConfig)
    atmosphere: AtmosphereConfig = spec(doc="clear-sky atmospheric transmission", factory=AtmosphereConfig)
    receiver: ReceiverConfig = spec(doc="every station's receiver unless overridden", factory=ReceiverConfig)
    stations: tuple[StationLinkConfig, ...] = spec(doc="per-station receiver overrides, by name", factory=tuple)
    onboard: OnboardDetectorConfig = spec(doc="the on-board detector (single downlink)", factory=OnboardDetectorConfig)
    night_sun_elevation_deg: float = spec(-18.0, doc="Sun elevation at the station below which the sky is night (astronomical twilight) [deg]", ge=-90, le=0)
    qkd: QkdConfig = spec(doc="BBM92: error correction, security parameters, coincidence window", factory=QkdConfig)

    def validate(self, path: str) -> None:
        names = [s.name for s in self.stations]
        for i, name in enumerate(names):
            if names.index(name) != i:
                raise ScenarioError(f"{path}.stations[{i}].name", name, "each station is overridden once: merge the entries")
        if self.dual_stations and (len(self.dual_stations) != 2 or self.dual_stations[0] == self.dual_stations[1]):
            raise ScenarioError(f"{path}.dual_stations", list(self.dual_stations), "name two different stations")

    def receiver_for(self, station: str) -> ReceiverConfig:
        """The receiver of ``station``: the default with that station's overrides applied."""
        over = next((s for s in self.stations if s.name == station), None)
        if over is None:
            return self.receiver
        changes = {
            f.name: getattr(over, f.name) for f in fields(over) if f.name in {g.name for g in fields(ReceiverConfig)} and getattr(over, f.name) is not None
        }
        return replace(self.receiver, **changes)

    def zenith_transmittance_for(self, station: str) -> float | None:
        """A station's zenith transmittance if set (its override, else ``atmosphere.zenith_transmittance``)."""
        over = next((s for s in self.stations if s.name == station), None)
        if over is not None and over.zenith_transmittance is not None:
            return over.zenith_transmittance
        return self.atmosphere.zenith_transmittance
