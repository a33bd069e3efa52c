# A vibration-heavy platform: frequent momentum dumps, regular thruster burns and a strong
# thermal snap at every eclipse exit; the controllers are asked to re-align several times
# an orbit.
name: vibration_heavy
description: >
  The Micius-like orbit on a platform with ten times the default vibration: shows how
  alignment speed turns into uptime when recalibrations are frequent.
seed: 2026
mission:
  orbits: 15
  controllers: [ha, sac]
thermal:                  # the bus: leo's 0.8-m, 70-kg aluminium box (the defaults)
  oven:
    setpoint_C: 26.9        # peak of the fibre-coupled brightness (python -m mission.source)
power:                    # leo's orbit and array: a one-axis drive about the orbit normal (cos beta = 0.999)
  array:
    pointing: one_axis
# Every number here is assumed (no published on-orbit record of fibre-mount shifts; see
# mission/disturbances.py): the default events at 6x / 13x / 3.3x their rates with larger
# knocks, and twice the default creep, on a stiffer mount that relaxes in 6 h rather than the
# default 12 h (with 12 h, the stationary axial spread would be 800 um against the 1,380 um
# between Z0 and the stage's near end). Stationary spread: 24 um per lateral axis and 570 um
# axially (disturbances.stationary_sigma_um); an optimum beyond the stage's travel rests on the
# end stop, and the summary counts that time (travel_held_s).
disturbances:
  relaxation_time_h: 6.0
  creep_lateral_sigma_um: 4.0
  creep_axial_sigma_um: 4.0
  events:
    - {name: wheel_desaturation, trigger: poisson, rate_per_day: 24, lateral_sigma_um: 8, axial_sigma_um: 200}
    - {name: thruster_firing, trigger: poisson, rate_per_day: 4, lateral_sigma_um: 20, axial_sigma_um: 500}
    - {name: eclipse_exit_snap, trigger: eclipse_exit, probability: 1.0, lateral_sigma_um: 10, axial_sigma_um: 200}
