"""One downlink arm per station and time step: its efficiency (link loss) and its noise counts.

The arm's efficiency is the product of everything between the photon leaving the source's
fibre and a detector click:

    eta = eta_tx-optics x clipping x collected(range, pointing, receiver aperture)
          x T_atm(elevation) x eta_rx-optics x eta_detector

(:mod:`.beam`, :mod:`.atmosphere`); the arm's noise is the receiver's dark counts plus the sky
background through its field of view and filter (:mod:`.background`). The link loss in dB is
``-10 log10(eta)``, detector included (as Micius's published link losses are quoted: Yin et
al., Science 356, 1140 (2017)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .atmosphere import slant_transmittance, zenith_transmittance
from .background import background_rate_hz, default_sky_radiance, sky_radiance
from .beam import clipping_transmission, collected_fraction, optimal_waist_m
from .config import LinkConfig, OnboardDetectorConfig, ReceiverConfig

__all__ = ["Arm", "link_wavelength_nm", "transmit_waist_m", "downlink_arm", "onboard_arm", "loss_dB"]


@dataclass(frozen=True)
class Arm:
    """One detection arm at the sample times: efficiency, noise counts and its detectors.

    Attributes:
        efficiency: photon-to-click efficiency at each sample (0 when the station cannot see).
        noise_hz: dark plus background counts at each sample [1/s].
        detectors: detectors sharing the counts (for the dead time).
        dead_time_s: each detector's non-paralysable dead time [s].
        jitter_s: FWHM timing jitter [s].
    """

    efficiency: np.ndarray
    noise_hz: np.ndarray
    detectors: int
    dead_time_s: float
    jitter_s: float


def link_wavelength_nm(link: LinkConfig, pump_wavelength_nm: float) -> float:
    """The downlinked photons' wavelength: ``link.wavelength_nm`` or twice the pump's (degenerate SPDC) [nm]."""
    return float(link.wavelength_nm) if link.wavelength_nm is not None else 2.0 * pump_wavelength_nm


def transmit_waist_m(link: LinkConfig) -> float:
    """The transmit beam's waist: set, or Klein & Degnan's optimum for the aperture [m]."""
    tx = link.transmitter
    return tx.waist_m if tx.waist_m is not None else optimal_waist_m(tx.aperture_m)


def loss_dB(efficiency):
    """``-10 log10(efficiency)`` [dB] (inf where nothing arrives)."""
    eta = np.asarray(efficiency, float)
    with np.errstate(divide="ignore"):
        return -10.0 * np.log10(np.where(eta > 0, eta, 0.0))


def downlink_arm(
    link: LinkConfig, station: str, altitude_m: float, wavelength_nm: float, range_m, elevation_deg, sun_elevation_deg, min_elevation_deg: float = 0.0
) -> Arm:
    """A station's arm at the samples (see the module notes).

    Args:
        link: the ``link:`` section.
        station: the station's name (for its overrides).
        altitude_m: the station's height (for the default zenith transmittance) [m].
        wavelength_nm: the photons' wavelength [nm].
        range_m, elevation_deg: slant range [m] and elevation [deg] of the satellite at each sample.
        sun_elevation_deg: the Sun's elevation at the station at each sample [deg].
        min_elevation_deg: below this the station does not receive (efficiency 0).
    """
    rx: ReceiverConfig = link.receiver_for(station)
    tx = link.transmitter
    lam_m = wavelength_nm * 1e-9
    waist = transmit_waist_m(link)
    el = np.asarray(elevation_deg, float)
    zen = link.zenith_transmittance_for(station)
    if zen is None:
        atm = link.atmosphere
        zen = zenith_transmittance(wavelength_nm, altitude_m, atm.angstrom_beta, atm.angstrom_alpha, atm.aerosol_scale_height_km)
    geo = collected_fraction(range_m, waist, lam_m, rx.aperture_m, tx.pointing_jitter_urad * 1e-6, tx.pointing_bias_urad * 1e-6)
    eta = (
        tx.optics_efficiency * clipping_transmission(tx.aperture_m, waist) * geo * slant_transmittance(el, zen) * rx.optics_efficiency * rx.detector_efficiency
    )
    eta = np.where(el >= min_elevation_deg, eta, 0.0)
    night0, day0 = default_sky_radiance(wavelength_nm)
    night = night0 if rx.night_sky_W_m2_sr_nm is None else rx.night_sky_W_m2_sr_nm
    day = day0 if rx.day_sky_W_m2_sr_nm is None else rx.day_sky_W_m2_sr_nm
    radiance = sky_radiance(sun_elevation_deg, night, day, link.night_sun_elevation_deg)
    sky = background_rate_hz(radiance, rx.aperture_m, rx.fov_urad, rx.filter_nm, rx.optics_efficiency * rx.detector_efficiency, wavelength_nm)
    return Arm(eta, rx.dark_count_hz + sky, rx.detectors, rx.dead_time_ns * 1e-9, rx.timing_jitter_ps * 1e-12)


def onboard_arm(onboard: OnboardDetectorConfig, n: int) -> Arm:
    """The on-board detector's arm of the single downlink at ``n`` samples (no link, no sky)."""
    return Arm(
        np.full(n, onboard.efficiency), np.full(n, onboard.dark_count_hz), onboard.detectors, onboard.dead_time_ns * 1e-9, onboard.timing_jitter_ps * 1e-12
    )
