# Micius-like dual downlink (Yin et al., Nature 582, 501 (2020): entanglement-based QKD between
# Delingha and Nanshan, 1120 km apart, both photons of each pair downlinked at once).
# The satellite, its orbit and the stations are Micius's; the SOURCE is this project's (the
# paper's PPLN, 775 nm pump, degenerate pairs at 1550 nm, 2e5 pairs/s into the fibre), not
# Micius's (405 nm pump, 810 nm pairs, ~5.9e6 pairs/s). docs/key.md puts the key beside
# Micius's published figures and says why they differ.
# Every field not written here takes its documented default (README, "Scenario reference").
name: micius_dual
description: >
  Micius orbit and ground stations (Delingha, Nanshan), dual downlink: each pair's photons go to
  both stations while both see the satellite, BBM92 key per pass, the paper's 1550 nm source.
seed: 2020

mission:
  orbits: 45                 # three days: dual passes at night are a few minutes every day or two
  controllers: [ha, model]

# Micius (NORAD 41731), TLE of 2017-05-21 (shared/reference/micius.md).
orbit:
  tle_line1: "1 41731U 16051A   17141.87236700 +.00000610 +00000-0 +27955-4 0  9995"
  tle_line2: "2 41731 097.3684 058.8057 0014110 010.8463 074.5413 15.24146399042517"
  start_utc: "2017-05-22T00:00:00Z"
  attitude: nadir            # the downlink transmitters look at the stations; the bus frame is LVLH

# The bus and array are leo's: a 0.8-m, 70-kg aluminium box (the thermal defaults) and a one-axis
# array drive about the orbit normal (cos beta = 0.999 at Micius's beta of -2.6 deg).
thermal:
  oven:
    setpoint_C: 26.9         # peak of the fibre-coupled brightness (python -m mission.source)
power:
  array:
    pointing: one_axis

stations:                    # micius.md; Micius's quantum links ran from ~10-15 deg elevation
  - {name: Delingha, latitude_deg: 37.378,  longitude_deg: 97.727, altitude_m: 3153, min_elevation_deg: 10}
  - {name: Nanshan,  latitude_deg: 43.4755, longitude_deg: 87.1767, altitude_m: 2080, min_elevation_deg: 10}

link:
  mode: dual
  dual_stations: [Delingha, Nanshan]
  transmitter:
    aperture_m: 0.3            # Micius's entanglement transmitters are 300 mm-class (Yin et al., Science 2017)
    waist_m: null              # assumed: Klein & Degnan's optimum for the aperture (a / 1.12)
    optics_efficiency: 0.8     # assumed
    pointing_jitter_urad: 1.0  # assumed: sub-urad to urad-class fine pointing (Micius reported urad-level tracking)
  atmosphere:                  # clear sky; zenith transmittance from Rayleigh + Angstrom at each station's height
    angstrom_beta: 0.1
    angstrom_alpha: 1.3
  receiver:                    # assumed at both stations: 1.2 m telescope (Delingha's is 1.2 m), SNSPDs at 1550 nm
    aperture_m: 1.2
    optics_efficiency: 0.5     # assumed: telescope, tracking optics and BBM92 analysis module
    detector_efficiency: 0.7   # assumed SNSPD; Micius used Si SPADs at 810 nm (~50-60 %)
    dark_count_hz: 100
    detectors: 4
    dead_time_ns: 50
    timing_jitter_ps: 100
    fov_urad: 100              # assumed
    filter_nm: 1.0             # assumed
  qkd:
    intrinsic_qber: 0.02       # assumed: V = 96 %, the polarisation visibility Micius-class sources reach in orbit
    ec_efficiency: 1.1
    eps_sec: 1.0e-10
    eps_cor: 1.0e-15
    coincidence_window_ns: 1.0
    optimise_window: true
