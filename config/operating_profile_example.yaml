# Prediction scenario with an operating profile (issue 16 item 1, docs/decisions.md D52): the
# seed's Figure 3-8 case (config/predict_table3_1.yaml) with a speed change, the drive torque it
# needs, a curve, the radius reduction and a circumferential hardness variation. Read by
# polywear_ros.programs.prediction.config.load_predict_config
# (`polywear predict --config config/operating_profile_example.yaml`); the `operating` keys are
# validated with the schemas OPERATING_* of polywear_ros/io/schemas.py. SI units; relative paths
# from the working directory, then from the repository.
# Exponents carry a sign (1.0e+6): YAML 1.1 (PyYAML) reads 1.0e6 as a string.
predict:
  model_config: config/wheelset_table3_1.yaml   # seed Table 3-1 wheelset (config/locomotive.yaml: the eight wheels)
  initial_oor:
    file: data/measured_oor_example.csv         # SYNTHETIC measured-like profile (see its header)
    angle_unit: deg
    value_unit: um
    angle_direction: with_rolling
    spikes: remove
    circumference_m: 3.927
  iterations: 10
  speed_mps: 19.444444444444443   # 70 km/h; with a speed profile each iteration starts at its first knot's speed
  amplification: 1.0e+4            # assumption: the seed's k for random track (3.3.7); with traction, a speed change and a curve entry inside the counted revolutions the wear is 10-20 times the Figure 3-8 case's and not periodic, and k = 1e6 would grow mm of run-out per iteration
  revolutions_per_iteration: 5
  max_order: 40
  settling_s: 0.3
  wear:
    model: kth
    nx: 50
    ny: 50
  output_rate_hz: 5000.0
  dt_s: 1.0e-4
  operating:
    # Speed V against the track position x from the iteration's run start (the 0.3 s lead-in
    # covers the first 5.8 m); constant acceleration between knots, the first speed before the
    # first knot and the last after the last. A list of such mappings gives one per iteration.
    # Here: 70 km/h, then 70 -> 72 km/h over 20 m (a = 0.27 m/s^2; illustrative: k repeats the
    # iteration's wear, so a traction step inside the counted revolutions is amplified too).
    speed_profile:
      distance_m: [8.0, 28.0]
      speed_mps: [19.444444444444443, 20.0]
    # Basic running resistance w0 = A + B v + C v^2 in N per kN of weight, v in km/h (the Davis
    # form). assumption: the SS-series electric locomotive values of the Chinese traction
    # calculation rules (TB/T 1407), 2.25 + 0.0190 v + 0.000320 v^2, quoted from memory and not
    # checked against the standard's text; plausible: 5.1 N/kN at 70 km/h, i.e. about 5 kN per
    # 100 t, the few N/kN of a locomotive's basic resistance. F_res per axle = M g w0 / 1000 with
    # M the model's vehicle mass per axle; the wheel torque is r F_res on top of r M a + I a / r.
    resistance:
      a_npkn: 2.25
      b_npkn_kmh: 0.019
      c_npkn_kmh2: 0.00032
    # Sections from x = 0 (straight after the last). radius_m > 0 left-hand, < 0 right-hand,
    # 0 or absent straight; cant_m raises the outer rail; transition_m (each end) only for the
    # locomotive (the single wheelset runs the steady curve while its contact is in the section).
    # assumption (illustrative): a 600 m curve with 100 mm cant, balanced at 77 km/h
    # (V^2 = g R h / s: 9.81 x 600 x 0.1 / 1.5), so the wheelset runs it with a small cant excess.
    route:
      - {length_m: 10.0}
      - {length_m: 30.0, radius_m: 600.0, cant_m: 0.1}
    # Wheel radius of the dynamics at iteration i = r0 - the accumulated mean radial wear.
    radius_reduction: true
    # Circumferential hardness H(theta) = H0 (1 + sum a_n cos(n theta + phi_n)) (seed 8.3 item 7);
    # the wear depth scales with H0 / H. assumption (illustrative): a 2 % order-19 variation (the
    # field's growing order, seed Table 5-1); the seed gives no measured hardness profile.
    hardness:
      orders: [19]
      amplitudes: [0.02]
      phases_rad: [0.0]
