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
    # Short-wave rail roughness (docs/decisions.md D37, D38): none | iso3095 | csv_bands |
    # csv_profile, added to both vertical rails (independent, new rails every iteration,
    # contact filter a = contact_semi_length_m, bands cut at 4 steps of dt_s per period).
    # none: the seed's perfect track of 3.3.3; e.g. iso3095 with rail_roughness_offset_db 0-10
    # for a real line (issue 12). Other fields: rail_roughness_csv, rail_roughness_band_m
    # [0.01, 0.4], rail_roughness_spacing_m 0.001, contact_semi_length_m 0.0086 (defaults).
    rail_roughness: none
    rail_roughness_offset_db: 0.0
  wear:
    model: kth                    # seed 3.2.3: KTH wear model, local method (FASTSIM)
    nx: 50                        # seed Figure 4-3: >= 50 elements per direction
    ny: 50
  output_rate_hz: 5000.0          # assumption: 25 samples per period of order 40 (198 Hz at 70 km/h); the wear is computed on every sample
  dt_s: 1.0e-4                    # dynamics default step (docs/decisions.md)
