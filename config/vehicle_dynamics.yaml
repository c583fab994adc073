# Node vehicle_dynamics: the dynamics model run block by block on the track irregularity of the
# topics, contact states and axle-box accelerations out (docs/architecture.md section 5.3).
# Ranges are those of polywear_ros/io/schemas.py VEHICLE_DYNAMICS (checked before ROS starts).
# Exponents carry a dot and a sign (1.0e-4): YAML 1.1 (PyYAML) reads 1e-4 as a string.
vehicle_dynamics:
  ros__parameters:
    # Dynamics parameter file (polywear_ros.physics.dynamics.load_model): absolute, relative to the
    # working directory, else to share/polywear_ros. The seed's Table 3-1 wheelset on a
    # co-running sleeper (chapter 3's prediction model).
    model_config: config/wheelset_table3_1.yaml
    # Vehicle speed, m/s, 0.01..200: 70 km/h = 19.44 m/s, the seed's locomotive speed
    # (4.4: "70 km/h for all scenarios"), the same as config/track_excitation.yaml.
    speed_mps: 19.44
    # Speed profile V(t) (docs/decisions.md D23): knot times, s from the run's start (0 first,
    # strictly increasing), and the speed at each, m/s, 0.01..200; linear between the knots, the
    # last speed held after the last. Empty (the default): the constant speed_mps. Each block
    # runs the profile's piece within it; not with iteration_mode.
    speed_profile_time_s: []
    speed_profile_mps: []
    # Simulated time per published block, s, 0.001..60. assumption: 0.1 s = 500 samples per
    # message at 5000 Hz, about half a wheel revolution at 70 km/h (0.2 s per revolution).
    block_s: 0.1
    # Distance to simulate, m (0 = until stopped). assumption: 0, the node follows the track
    # topic for as long as the suite runs.
    length_m: 0.0
    # Largest RK4 step, s, 1e-7..1e-4: docs/architecture.md 4.6 (dt <= 1e-4 s unless shown stable
    # and accurate larger); the library reduces it to divide the output period.
    dt_s: 1.0e-4
    # Output rate, Hz (<= 1 / dt_s): 5000 Hz, the sampling rate of the seed's axle-box
    # measurements (5.4.2), so simulated and measured acceleration compare at the same rate.
    output_rate_hz: 5000.0
    # Traction torque per axle about +y, N m (> 0 tractive). 0: free rolling (seed 3.3.3).
    traction_torque_nm: 0.0
    # Run on /polywear/track/irregularity (track_excitation); false = a perfect track.
    use_irregularity_topic: true
    # Track needed beyond both ends of a block's contact positions, m, 0..1000.
    # assumption: 1 m, more than the 0.05 m grid spacing of track_excitation; a model whose
    # wheelsets read the track at offsets from the contact position needs its largest offset.
    irregularity_margin_m: 1.0
    # Simulated seconds per wall-clock second (0 = as fast as possible, 1 = real time).
    realtime_factor: 0.0
    # OOR update boundary, wheel revolutions (0 = at the next block). assumption: 5, the default
    # of config/oor_estimator.yaml, so a new profile applies at the start of the next iteration.
    revolutions_per_iteration: 5
    # Before the first block, wait up to this long for a latched OorProfile of a present
    # /polywear/oor publisher, s (assumption: 2 s, ample for discovery on one host).
    oor_wait_s: 2.0
    # Subscribers of /polywear/contact to wait for before the first block (0 = do not wait).
    wait_for_subscribers: 1
    # Exit with code 0 when length_m is simulated and acknowledged (with length_m > 0).
    exit_when_done: true
    # ros_time: stamps = the node's clock at the first block + simulated time; zero: the
    # simulated time itself (reproducible stamps).
    stamp_origin: ros_time
    # header.frame_id of the published blocks.
    frame_id: vehicle
    # Prediction-loop iterations (polywear predict --over-ros): every iteration a new run from
    # the static equilibrium with the latest OorProfile of every wheel, lead-in not published,
    # exactly revolutions_per_iteration revolutions published, then wait for the profiles of the
    # next iteration. false: one continuous run (length_m, the track topic).
    iteration_mode: false
    # iteration_mode: lead-in per run, s, 0..60 (0.3 s as config/predict_table3_1.yaml: about 16
    # time constants of the P2 mode of Table 3-1).
    settling_s: 0.3
    # iteration_mode: finish when this iteration has come back for every wheel (0: until
    # stopped).
    iterations: 0
