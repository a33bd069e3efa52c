# A power-starved satellite: a small array and battery, so the state of charge hits the
# scheduler's floor in eclipse; windows are refused, and at the bottom the power system
# sheds the oven heater, the crystal cools and leaves phase matching.
name: power_starved
description: >
  The Micius-like orbit with a 0.3 m2 array and a 60 Wh battery: alignment windows compete
  with the oven heater for power; shows what a tight energy budget costs in uptime.
seed: 2026
mission:
  orbits: 15
  controllers: [ha, sac]
thermal:                       # the bus: leo's 0.8-m, 70-kg aluminium box (the defaults)
  oven:
    setpoint_C: 26.9             # peak of the fibre-coupled brightness (python -m mission.source)
power:
  array:                         # leo's orbit and array: a one-axis drive about the orbit normal (cos beta = 0.999)
    pointing: one_axis
  array_area_m2: 0.36          # ~110 W in full sun: generation only just covers the ~66 W load
  capacity_Wh: 60
  initial_soc: 0.8
  min_soc: 0.4                 # windows need at least 40 % charge
  heater_shed_soc: 0.25        # below 25 % the oven heater is shed
  alignment_power_W: 15
