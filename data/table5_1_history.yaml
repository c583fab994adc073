# Example wheel history: the seed's tracking test (section 5.3, Table 5-1 and the text under
# Figures 5-9/5-10, ../shared/reference/000_db6cdff8b5e9f8e9.txt): the order-19 roughness level
# (dB re 1 um, the average of the 16 wheels of two coupled electric locomotives) at the four
# measurements. Loaded by `polywear fleet example` (polywear_ros/programs/fleet/example.py).
#
# Odometer origin: the re-profiling before tracking test 1 (its date is not given); tracking test
# 1 is 104,800 km after it, the re-profiling of test 2 is at that odometer, tests 3 and 4 are
# 27,400 and 49,800 km after that. Level -> run-out: a pure order-19 harmonic of amplitude
# a = 10^(L/20) um has run-out 2a (seed Eq. 5-3; the other orders are left out, so the run-out is
# that of order 19 alone).
source: "seed 5.3, Table 5-1 (dates, distances); text under Figure 5-9 (levels of order 19)"
vehicle: seed-5.3
wheel: mean
order: 19
measurements:
  - {test: 1, date: "2014-12-14", odometer_km: 104800, level_db: 21.51, note: "104,800 km before re-profiling"}
  - {test: 3, date: "2015-02-09", odometer_km: 132200, level_db: 18.96, note: "27,400 km after re-profiling"}
  - {test: 4, date: "2015-03-28", odometer_km: 154600, level_db: 22.74, note: "49,800 km after re-profiling"}
reprofilings:
  - {test: 2, date: "2014-12-18", odometer_km: 104800, level_db: 12.0, note: "0 km after re-profiling: 'only being reduced to about 12 dB'"}
# The limit of the example: the level at which this depot re-profiled (tracking test 1, 21.51 dB,
# "due to the excessive vibration"), as the run-out of order 19: 2 x 10^(21.51/20) um = 23.8 um.
limit_level_db: 21.51
