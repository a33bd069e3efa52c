# leo with a strong mismatch between the world and every controller's model (issue 22, item 3):
# a large beam-to-fibre tilt (static, bending with temperature, knocks), an aberrated coupling
# lens, and an on-board peak-rate estimate that starts 10 % too bright. Everything else is leo's.
# The assumptions behind each number: design/onboard_knowledge.md.
name: mismatch_strong
description: >
  leo (Micius-like orbit, the paper's PPLN source) with strong tilt (3 / 1.5 mrad static,
  -150 / -100 urad/K bending, knocks tilting by d / 20 mm), lens aberration (0.08 waves spherical,
  0.06 waves astigmatism, 1 um/K focus shift) and a +10 % initial peak-rate bias.
seed: 2026

source:
  pump:
    ageing_percent_per_year: 2.0
  detector:
    efficiency_change_percent_per_year: -1.0

bench:
  tilt:
    static_mrad: [3.0, 1.5]
    bending_urad_per_K: [-150, -100]   # the bench runs ~10 K below its 20 C reference: +1.5 / +1.0 mrad more
    knock_lever_arm_mm: 20
  aberration:
    spherical_waves: 0.08
    astigmatism_waves: 0.06
    focus_shift_um_per_K: 1.0

mission:
  orbits: 75
  step_s: 30
  controllers: [ha, sac_mission, model]

orbit:
  tle_line1: "1 41731U 16051A   17141.87236700 +.00000610 +00000-0 +27955-4 0  9995"
  tle_line2: "2 41731 097.3684 058.8057 0014110 010.8463 074.5413 15.24146399042517"
  start_utc: "2017-05-22T00:00:00Z"

stations:
  - {name: Nanshan,  latitude_deg: 43.4755, longitude_deg: 87.1767,  altitude_m: 2080, min_elevation_deg: 10}
  - {name: Delingha, latitude_deg: 37.378,  longitude_deg: 97.727,   altitude_m: 3153, min_elevation_deg: 10}
  - {name: Xinglong, latitude_deg: 40.396,  longitude_deg: 117.577,  altitude_m: 893,  min_elevation_deg: 10}

thermal:
  oven:
    setpoint_C: 28.4
    max_power_W: 3.0

power:
  capacity_Wh: 200
  min_soc: 0.3
  alignment_power_W: 10

schedule:
  max_window_s: 1800
  max_alignment_s_per_orbit: 2400
  pass_guard_s: 120

# The benchmark on this scenario runs on its true bench with the satellite's knowledge.
benchmark:
  world: true

onboard:
  peak_rate_bias: 0.10
  calibration_temperature_error_C: 0.02
  noise_gate_s: 30
  local_peak_stall_s: 900
