# Micius-like low Earth orbit: a PPLN type-0 source (the paper's Supplementary Note 1)
# coupled into single-mode fibre on a ~500 km sun-synchronous satellite.
# Every field not written here takes its documented default (README, "Scenario reference").
name: leo
description: >
  Micius-like satellite (NORAD 41731, ~500 km sun-synchronous, i = 97.4 deg) carrying the
  paper's 10 mm PPLN source; the HA, a learned controller and a model-based one re-align the
  input fibre after drift and vibration.
seed: 2026

source:
  crystal:
    length_mm: 10.0            # paper, Supplementary Note 1
    poling_period_um: 19.388   # paper, at 25 C
    period_reference_C: 25.0
    expansion_alpha_per_K: 1.54e-5
    expansion_beta_per_K2: 5.3e-9
  pump:
    wavelength_nm: 775.0       # paper
    power_mW: 0.2
    ageing_percent_per_year: 2.0   # world: pump output decline, unknown on board (assumption)
  pair_rate_per_mW_hz: 1.0e+6
  detector:
    part: free-running InGaAs SPAD, ID Qube NIR FR class (typical)
    efficiency: 0.10
    dark_count_rate_hz: 500
    background_rate_hz: 100
    dead_time_us: 5
    efficiency_change_percent_per_year: -1.0   # world: radiation damage of the SPAD (assumption)

bench:
  input_fibre:                 # SMF-28 (MFD 10.4 um at 1550 nm) behind a 260 um micro-lens
    mode_field_diameter_um: 10.4
    focal_length_um: 260.0
    fibre_to_lens_um: 291.2
  output_fibre:
    mode_field_diameter_um: 10.4
    focal_length_um: 260.0
    fibre_to_lens_um: 291.2
  stage:
    r_max_um: 500
    z_min_um: 200
    z_max_um: 4000
    speed_um_per_s: 50
    settle_s: 0.5
  # The world's coupling, richer than every controller's Gaussian model (issue 22; assumptions and
  # their sources: design/onboard_knowledge.md). Realistic, small: together < 1 % of the peak.
  tilt:
    static_mrad: [0.5, 0.0]        # residual pointing after assembly (bonded collimator class: <= 1 mrad)
    bending_urad_per_K: [10, 5]    # bench bending with temperature (bimetal-like, Al bench)
    knock_lever_arm_mm: 50         # a mount displacement d tilts the fibre by d / 50 mm
  aberration:
    spherical_waves: 0.02          # lambda/50 at the beam's 1/e^2 radius: a diffraction-limited micro-lens
    astigmatism_waves: 0.01
    focus_shift_um_per_K: 0.05     # thermo-optic focal shift of the lens, imaged to the waist

mission:
  orbits: 75                 # five days (94.5 min period): one day hides how controllers wear over days
  step_s: 30
  controllers: [ha, sac_mission, model]   # the paper's sac: --controllers ha,sac,sac_mission,model

# Micius (NORAD 41731), TLE of 2017-05-21 as distributed with the OpenSATQKD Micius presets
# (shared/reference/micius.md); ~500 km sun-synchronous, i = 97.37 deg.
orbit:
  tle_line1: "1 41731U 16051A   17141.87236700 +.00000610 +00000-0 +27955-4 0  9995"
  tle_line2: "2 41731 097.3684 058.8057 0014110 010.8463 074.5413 15.24146399042517"
  start_utc: "2017-05-22T00:00:00Z"
  attitude: nadir            # the source's fibre links look down at the stations; the bus frame is LVLH

stations:                    # Micius ground stations (micius.md); links from ~10 deg elevation
  - {name: Nanshan,  latitude_deg: 43.4755, longitude_deg: 87.1767,  altitude_m: 2080, min_elevation_deg: 10}
  - {name: Delingha, latitude_deg: 37.378,  longitude_deg: 97.727,   altitude_m: 3153, min_elevation_deg: 10}
  - {name: Xinglong, latitude_deg: 40.396,  longitude_deg: 117.577,  altitude_m: 893,  min_elevation_deg: 10}

# The bus: a 0.8-m, ~100-kg-class box, a third of each face bare radiator (1.27 m^2), the rest
# MLI; 70 kg of panels and the boxes on them as aluminium 6061 (62.7 kJ/K), a 4.5-kg aluminium
# bench (4.0 kJ/K) and a 75-g copper oven (28.9 J/K). Heat capacities from mass x c_p
# (mission/thermal/materials.py gives each c_p's source).
thermal:
  structure:
    size_m: [0.8, 0.8, 0.8]
    mass_kg: 70
    material: aluminium_6061
  bench:
    mass_kg: 4.5
    material: aluminium_6061
  oven:
    mass_kg: 0.075
    material: copper
    setpoint_C: 26.9         # peak of the fibre-coupled brightness for this geometry (python -m mission.source: 26.91 C)
    max_power_W: 3.0

# Array: a one-axis drive about the orbit normal (the usual choice on a nadir-pointing LEO bus):
# at Micius's beta of -2.6 to -2.8 deg it loses cos(beta) = 0.999; a body-fixed panel would lose
# the orbit-mean cosine (~0.64 on the zenith face), a two-axis gimbal would gain 0.1 %.
power:
  array:
    pointing: one_axis
  capacity_Wh: 200
  min_soc: 0.3
  alignment_power_W: 10

# disturbances: the defaults of mission/disturbances.py, all assumed (its docstring says why):
# a mount relaxing with tau = 12 h, 2 um of creep per axis, momentum dumps 4/day (5 um lateral,
# 150 um axial), thruster firings 0.3/day (15 / 400 um), a snap at 30 % of eclipse exits (6 / 100 um).

schedule:
  max_window_s: 1800
  max_alignment_s_per_orbit: 2400
  pass_guard_s: 120

# What the flight software knows (issue 22): the peak-rate estimate starts at the true aligned
# rate (bias 0) from a ground calibration whose temperature axis is 0.02 K off; the noise rate is
# a 30 s shutter count; the local-peak rule (900 s without progress) bounds a wrong estimate.
onboard:
  peak_rate_bias: 0.0
  calibration_temperature_error_C: 0.02
  noise_gate_s: 30
  local_peak_stall_s: 900
