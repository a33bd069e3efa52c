"""Physical constants and unit conversions, one home for each (SI; sources beside each value).

Pure Python: every layer may import this module, and it imports nothing.
"""

from __future__ import annotations

__all__ = [
    "SPEED_OF_LIGHT_M_PER_S",
    "STEFAN_BOLTZMANN_W_PER_M2_K4",
    "ZERO_CELSIUS_K",
    "EARTH_MU_M3_S2",
    "EARTH_RADIUS_M",
    "EARTH_MEAN_RADIUS_M",
    "SUN_RADIUS_M",
    "SECONDS_PER_HOUR",
    "SECONDS_PER_DAY",
]

#: Speed of light in vacuum [m/s] (exact, SI definition).
SPEED_OF_LIGHT_M_PER_S = 299_792_458.0
#: Stefan-Boltzmann constant [W m^-2 K^-4] (CODATA 2018, exact since the 2019 SI).
STEFAN_BOLTZMANN_W_PER_M2_K4 = 5.670374419e-8
#: 0 degC in kelvin (SI definition).
ZERO_CELSIUS_K = 273.15

#: Earth's gravitational parameter GM [m^3/s^2] (WGS84 / EGM96 value, NIMA TR8350.2 Table 3.1;
#: IERS Conventions 2010 Table 1.1 gives 3.986004418e14 as well).
EARTH_MU_M3_S2 = 3.986004418e14
#: Earth's equatorial radius [m] (WGS84 semi-major axis), used as the radius of the shadowing sphere.
EARTH_RADIUS_M = 6_378_137.0
#: WGS84 inverse flattening 1/f (NIMA TR8350.2 Table 3.1): the ellipsoid of geodetic latitude and height.
WGS84_INVERSE_FLATTENING = 298.257223563
#: Earth's mean radius R1 [m] (IUGG; Moritz, *Geodetic Reference System 1980*): the sphere of the
#: view-factor and albedo integrals (thermal loads).
EARTH_MEAN_RADIUS_M = 6_371_008.8
#: Nominal solar radius [m] (IAU 2015 Resolution B3: 695,700 km; 696,000 km is the classic
#: value used here, as in Montenbruck & Gill, *Satellite Orbits*, 2000, Sec. 3.4.2).
SUN_RADIUS_M = 696_000_000.0

SECONDS_PER_HOUR = 3600.0
SECONDS_PER_DAY = 86400.0
