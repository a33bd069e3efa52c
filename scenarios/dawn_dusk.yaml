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
  attitude: nadir               # the fibre links look down; the Sun stays on the +y (-orbit normal) side
# The leo crystal (19.388 um; peak 26.91 C with the default collection geometry). Riding the
# terminator, the satellite sees mostly night-side Earth (albedo of the visible sunlit cap ~7 W).
# The bus: leo's 0.8-m, 70-kg aluminium box (mission/thermal/config.py defaults). Nadir-pointing at
# beta ~ -74 deg the Sun lights the +y face (cos 0.96) and the +-x faces by turns: 0.276 m^2 of bare
# area faces the Sun on average (the old fixed area was 0.35 m^2), at (1 AU/r)^2 = 0.968 in June:
# 182 W of sunlight on the structure, not 238 W. The structure settles at 1.4-1.8 C and the bench
# at 9.3 C, 17.6 K below the set point, which a heater-only oven holds on 0.84 W (20 Wh/day)
# (design/attitude_pointing.md). A crystal re-poled to a hotter peak is not needed.
thermal:
  oven:
    setpoint_C: 26.9            # peak of the fibre-coupled brightness (python -m mission.source: 26.91 C)
  initial:                      # the periodic state (last day of a 60-orbit oracle run)
    structure_C: 1.6
    bench_C: 9.3
    oven_C: 26.9
# Array: body-fixed, facing the orbit normal on the Sun's side, as dawn-dusk buses carry it: at
# beta ~ -74 deg it sees cos = |sin beta| = 0.96 all orbit; a one-axis drive about the orbit
# normal would see cos(beta) = 0.27 (49 W against a 65 W load), a two-axis gimbal 1.00.
power:
  array:
    pointing: fixed
    normal_body: [0, 1, 0]
