# Dawn-dusk sun-synchronous orbit in northern summer: the orbit rides the terminator, so
# there is (almost) no eclipse and the structure barely cycles. Use it to see how much of
# the misalignment is thermal (little here) and how much is vibration and creep.
name: dawn_dusk
description: >
  600 km dawn-dusk sun-synchronous orbit (i = 97.79 deg, ascending node on the terminator) at
  the June solstice: beta ~ -74 deg, no eclipse; the source sees little thermal cycling.
seed: 2026
mission:
  orbits: 15
  controllers: [ha, sac]
orbit:
  altitude_km: 600
  inclination_deg: 97.79        # sun-synchronous at 600 km (nodal regression 0.9856 deg/day)
  eccentricity: 0.0
  raan_deg: 0.0                 # with the Sun at RA ~ 90 deg: ascending node at 06:00 local time
  start_utc: "2017-06-21T00:00:00Z"
# The leo crystal (19.388 um, peak 28.42 C). Riding the terminator, the satellite sees mostly
# night-side Earth: the albedo of the visible sunlit cap is ~8 W, and the bench settles at
# 21.5-22.4 C, 6 K below the set point, which a heater-only oven holds on 0.34 W
# (design/earth_loads.md). A crystal re-poled to 19.33 um (peak 44.8 C) is not needed; it
# would cost 0.74 W more heater.
thermal:
  oven:
    setpoint_C: 28.4
  initial:                      # the periodic state (last day of a 75-orbit run)
    structure_C: 15.0
    bench_C: 21.6
    oven_C: 28.4
