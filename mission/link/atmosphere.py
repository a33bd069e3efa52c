"""Clear-sky transmission vs elevation, and the zenith transmittance by wavelength and station height.

**Air mass.** Kasten & Young, Appl. Opt. 28, 4735 (1989), eq. (3), for the elevation ``h``
[deg] (the relative optical air mass; 1 at the zenith, 1.994 at 30 deg, 5.6 at 10 deg; the
plane-parallel ``1 / sin h`` is within 1 % above 30 deg):

    X(h) = 1 / (sin h + 0.50572 (h + 6.07995)^-1.6364).

The slant transmittance is ``T(h) = T_zenith ** X(h)`` (Beer-Lambert along the slant path, all
absorbers scaled alike, which slightly overweights the aerosol at low elevation).

**Zenith transmittance** (a default when the scenario gives none): Rayleigh scattering plus
aerosol extinction, the two continuum losses of the atmospheric windows (810, 850 and 1550 nm
lie between the absorption bands of O2 and H2O, which are not modelled):

- Rayleigh optical depth at sea level, Hansen & Travis, Space Sci. Rev. 16, 527 (1974):
  ``tau_R = 0.008569 lambda^-4 (1 + 0.0113 lambda^-2 + 0.00013 lambda^-4)``, ``lambda`` in um,
  scaled by the pressure ``exp(-z / 8.43 km)`` at the station's height ``z``;
- aerosol optical depth, Angstrom's law ``tau_a = beta lambda^-alpha`` (``lambda`` in um), scaled
  by ``exp(-z / H_a)`` with the aerosol scale height ``H_a`` (boundary-layer aerosol).

With the defaults (beta = 0.1, alpha = 1.3, H_a = 1.2 km) this gives 0.86 at 810 nm and 0.94 at
1550 nm at sea level, and 0.98 / 0.99 at Delingha's 3153 m: high, dry desert sites are why
Micius's stations sit where they do. Clouds are not modelled (a link is clear or absent).
"""

from __future__ import annotations

import numpy as np

__all__ = ["air_mass", "rayleigh_optical_depth", "zenith_transmittance", "slant_transmittance"]

#: Scale height of the atmosphere's pressure [km] (US Standard Atmosphere 1976, lower troposphere).
PRESSURE_SCALE_HEIGHT_KM = 8.43


def air_mass(elevation_deg):
    """The relative optical air mass at ``elevation_deg`` (Kasten & Young 1989; see the module notes)."""
    h = np.clip(np.asarray(elevation_deg, float), 0.0, 90.0)
    return 1.0 / (np.sin(np.radians(h)) + 0.50572 * (h + 6.07995) ** -1.6364)


def rayleigh_optical_depth(wavelength_nm: float, altitude_m: float = 0.0) -> float:
    """Rayleigh optical depth of the atmosphere above ``altitude_m`` (Hansen & Travis 1974)."""
    lam = wavelength_nm / 1000.0
    tau0 = 0.008569 * lam**-4 * (1.0 + 0.0113 * lam**-2 + 0.00013 * lam**-4)
    return float(tau0 * np.exp(-altitude_m / 1000.0 / PRESSURE_SCALE_HEIGHT_KM))


def zenith_transmittance(
    wavelength_nm: float, altitude_m: float = 0.0, angstrom_beta: float = 0.1, angstrom_alpha: float = 1.3, aerosol_scale_height_km: float = 1.2
) -> float:
    """Clear-sky zenith transmittance above a station: Rayleigh + Angstrom aerosol (see the module notes)."""
    lam = wavelength_nm / 1000.0
    tau_a = angstrom_beta * lam**-angstrom_alpha * np.exp(-max(altitude_m, 0.0) / 1000.0 / aerosol_scale_height_km)
    return float(np.exp(-(rayleigh_optical_depth(wavelength_nm, max(altitude_m, 0.0)) + tau_a)))


def slant_transmittance(elevation_deg, zenith: float):
    """Transmittance along the slant path at ``elevation_deg``: ``zenith ** air_mass`` (0 below the horizon)."""
    el = np.asarray(elevation_deg, float)
    return np.where(el > 0.0, zenith ** air_mass(el), 0.0)
