"""Sky background at a ground receiver: radiance by day or night from the Sun's elevation, through FOV and filter.

A receiver of aperture area ``A``, full field of view ``theta`` (solid angle ``pi theta^2 / 4``)
and filter width ``d_lambda`` sees from a sky of spectral radiance ``L`` [W m^-2 sr^-1 nm^-1]
the photon rate (the radiometric count of e.g. Miao et al., New J. Phys. 7, 215 (2005))

    N = L A Omega d_lambda eta / (h c / lambda).

**Which sky.** Night when the Sun is below ``night_sun_elevation_deg`` (-18 deg, astronomical
twilight) at the station, day when it is above the horizon, and the radiance interpolated
in its logarithm between the two through twilight. The Moon is not modelled (a moonlit sky is
~10-100x brighter than a moonless one: set the night radiance for that).

**Default radiances** (order of magnitude; set ``link.receiver.night_sky_W_m2_sr_nm`` /
``day_sky_W_m2_sr_nm`` for a site): from the moonless zenith sky brightness of a dark site
in magnitudes per square arcsecond, V ~ 21.9, I ~ 20.0, H ~ 14.0 (the near-infrared night sky
is OH airglow), with the Johnson/Bessell zero points (Bessell, Coulson & Ford, A&A Suppl. 1998)
and 4.25e10 arcsec^2 per sr; the clear daytime sky from V ~ 4 mag/arcsec^2, scaled by the solar
spectrum and ``lambda^-2`` (between Rayleigh's ``lambda^-4`` and aerosol's ``lambda^-1.3``).
Interpolated in log-log between the tabulated wavelengths, held flat outside them.
"""

from __future__ import annotations

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S

__all__ = ["PLANCK_J_S", "default_sky_radiance", "sky_radiance", "background_rate_hz"]

PLANCK_J_S = 6.62607015e-34  #: Planck constant [J s] (SI, exact)

# wavelength [nm] -> (moonless night, clear day) zenith sky radiance [W m^-2 sr^-1 nm^-1] (module notes).
_SKY_TABLE = np.array(
    [
        [550.0, 2.7e-9, 3.9e-2],
        [800.0, 4.8e-9, 1.1e-2],
        [1630.0, 1.2e-7, 5.0e-4],
    ]
)


def default_sky_radiance(wavelength_nm: float) -> tuple[float, float]:
    """The default (night, day) sky radiance at ``wavelength_nm`` [W m^-2 sr^-1 nm^-1] (module notes)."""
    x = np.log(_SKY_TABLE[:, 0])
    lx = np.log(wavelength_nm)
    night = float(np.exp(np.interp(lx, x, np.log(_SKY_TABLE[:, 1]))))
    day = float(np.exp(np.interp(lx, x, np.log(_SKY_TABLE[:, 2]))))
    return night, day


def sky_radiance(sun_elevation_deg, night: float, day: float, night_sun_elevation_deg: float = -18.0):
    """The sky radiance for the Sun's elevation at the station: night, day, log-interpolated through twilight."""
    s = np.asarray(sun_elevation_deg, float)
    if night_sun_elevation_deg >= 0.0:  # no twilight band (night_sun_elevation_deg = 0): night below the horizon, day from it
        frac = (s >= 0.0).astype(float)
    else:
        frac = np.clip((s - night_sun_elevation_deg) / (0.0 - night_sun_elevation_deg), 0.0, 1.0)
    lo, hi = np.log(max(night, 1e-300)), np.log(max(day, 1e-300))
    out = np.exp(lo + frac * (hi - lo))
    return np.where(frac <= 0.0, night, out)


def background_rate_hz(radiance_W_m2_sr_nm, aperture_m: float, fov_urad: float, filter_nm: float, efficiency: float, wavelength_nm: float):
    """Detected sky photons per second at a receiver (see the module notes)."""
    area = np.pi * (0.5 * aperture_m) ** 2
    omega = np.pi * (0.5 * fov_urad * 1e-6) ** 2
    photon_J = PLANCK_J_S * SPEED_OF_LIGHT_M_PER_S / (wavelength_nm * 1e-9)
    return np.asarray(radiance_W_m2_sr_nm, float) * area * omega * filter_nm * efficiency / photon_J
