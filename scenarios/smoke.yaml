# A tiny scenario for the tests: the defaults (Micius-like orbit and source), short runs. Its bus and
# array are the defaults: leo's 0.8-m, 70-kg aluminium box, nadir-pointing, a one-axis array drive.
name: smoke
description: Smallest useful scenario; the test-suite runs it end to end in seconds.
seed: 7
mission:
  orbits: 2
  controllers: [ha, oracle]
benchmark:
  trials: 20
