# An ISS-like 51.6 deg orbit at 420 km: eclipses of ~36 min that drift with the beta angle,
# passes over the Micius stations at changing local times.
name: iss_like
description: >
  420 km, 51.6 deg inclination (ISS-like) circular orbit; eclipses up to ~36 min per 92.6 min
  orbit; the Micius stations see it at all local times.
seed: 2026
mission:
  orbits: 15
  controllers: [ha, sac]
orbit:
  altitude_km: 420
  inclination_deg: 51.6
  eccentricity: 0.0
  raan_deg: 30.0
  start_utc: "2017-05-22T00:00:00Z"
  attitude: nadir
thermal:                      # the bus: leo's 0.8-m, 70-kg aluminium box (the defaults)
  oven:
    setpoint_C: 26.9          # peak of the fibre-coupled brightness (python -m mission.source)
# Array: a two-axis gimbal, as the ISS carries (alpha and beta joints): beta runs from -8 to
# -24 deg over these 15 orbits and through +-75 deg over its 60-day cycle, where a one-axis drive
# would keep only cos(beta) (0.26 at 75 deg).
power:
  array:
    pointing: two_axis
