# Prediction scenario of seed Figure 3-8 (section 3.3.3): OOR evolution from a measured initial
# OOR, no rail irregularity. Read by polywear_ros.programs.prediction.config.load_predict_config
# (`polywear predict --config config/predict_table3_1.yaml`). SI units; relative paths are taken
# from the working directory, then from the repository.
# Exponents carry a sign (1.0e+6): YAML 1.1 (PyYAML) reads 1.0e6 as a string.
predict:
  model_config: config/wheelset_table3_1.yaml   # seed Table 3-1 wheelset on a co-running sleeper
  initial_oor:
    # assumption: the seed's measured OOR is not published; data/measured_oor_example.csv is a
    # SYNTHETIC measured-like profile (orders 1, 2, 8, 19, 23 and 0.3 um noise), see its header.
    file: data/measured_oor_example.csv
    angle_unit: deg
    value_unit: um
    angle_direction: with_rolling
    spikes: remove                # EN 15610 spike removal (the file has a +25 um one-sample spike)
    circumference_m: 3.927        # 2 pi 0.625 m (Table 3-1 radius), needed by the spike check
  iterations: 10                  # seed 3.3.3: "the number of iterations is 10"
  speed_mps: 19.444444444444443   # 70 km/h (seed 3.3.3)
  amplification: 1.0e+6           # seed 3.3.3: "the amplification coefficient is 1x10^6"
  revolutions_per_iteration: 5    # seed 3.3.3: five (one is enough for a periodic OOR, 3.3.4.1)
  max_order: 40                   # seed 3.3.3: "the orders above 40 are filtered"
  settling_s: 0.3                 # assumption: lead-in discarded before the revolutions; 16 time constants of the P2 mode (56 Hz, damping ratio 0.05)
  track:
    kind: none                    # seed 3.3.3: "no rail irregularity is applied"
  wear:
    model: kth                    # seed 3.2.3: KTH wear model, local method (FASTSIM)
    nx: 50                        # seed Figure 4-3: >= 50 elements per direction
    ny: 50
  output_rate_hz: 5000.0          # assumption: 25 samples per period of order 40 (198 Hz at 70 km/h); the wear is computed on every sample
  dt_s: 1.0e-4                    # dynamics default step (docs/decisions.md)
