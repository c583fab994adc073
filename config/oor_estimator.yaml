# Node oor_estimator, simulation mode: the OOR prediction loop of seed 3.2 (Figures 3-1, 3-12).
# Ranges are those of polywear_ros/io/schemas.py OOR_ESTIMATOR (checked before ROS starts).
# Exponents carry a sign (1.0e+6): YAML 1.1 (PyYAML) reads 1.0e6 as a string.
oor_estimator:
  ros__parameters:
    # simulation (WearIncrement on /polywear/wear -> updated OOR on /polywear/oor) or measured
    # (AxleBoxAcceleration on /polywear/axlebox/measured -> estimated OOR on
    # /polywear/oor/estimated, the monitoring pipeline of config/monitor.yaml; see the
    # "measured mode" block at the end).
    mode: simulation
    # Revolutions averaged per iteration, 1..1e6. Seed 3.3.3 (Figure 3-8) uses 5 ("although one
    # is enough" for the initial OOR alone, 3.3.4.1); with random track irregularity the average
    # converges after about 1000 revolutions (3.3.4.2, Figure 3-10), which 3.3.7 uses.
    revolutions_per_iteration: 5
    # Amplification coefficient k [-], 0..1e12: OOR_new = OOR - k W, W the average wear per
    # revolution, so one iteration stands for k revolutions. Seed 3.3.3: 1e6 with the initial OOR
    # alone; 3.3.7: 1e4 with random track irregularity (larger k lifted the wheel off the rail).
    # The seed gives no criterion: a compromise between accuracy and run time (3.2.2 step 4).
    amplification: 1.0e+6
    # Highest order kept by the modified Fourier filter (and the length of order_level_db),
    # 1..32767 and < grid_size / 2. Seed 3.3.3 filters the orders above 40.
    max_order: 40
    # Points of the circumferential grid, 16..65536: 4096 (seed 3.2.2 step 3,
    # docs/conventions.md 5).
    grid_size: 4096
    # Nominal wheel radius r0 [m], 0.1..2: seed Table 3-1 (locomotive, 0.625 m). The represented
    # distance of a profile is sum(k) * 2 pi r0; the radius is not changed by wear (seed 3.2.1).
    nominal_radius_m: 0.625
    # Initial OOR of every wheel: a measured-profile CSV (load_oor_csv: one turn, header line,
    # detrended, resampled to the grid, mean removed), e.g. data/measured_oor_example.csv
    # (synthetic, measured-like); empty: a perfectly round wheel (zeros).
    initial_profile_csv: ""
    # Per-wheel initial profiles overriding the shared one: ["1L=path/1L.csv", "1R=path/1R.csv"].
    initial_profiles: []
    # Columns of those CSV files: angle unit (deg | rad | m of arc length, with 2 pi r0), value unit
    # (m | mm | um) and angle direction (with_rolling | against_rolling, theta of
    # docs/conventions.md 5).
    csv_angle_unit: deg
    csv_value_unit: um
    csv_angle_direction: with_rolling
    # Wheels whose starting profile is published at start-up (those of initial_profiles and of the
    # state file always are), so that vehicle_dynamics can start from it; any wheel id is accepted.
    wheels: []
    # NPZ file with every wheel's profile, iteration and distance, written after every iteration
    # (atomically) and reloaded at start if present, so that a stopped run resumes where it stopped.
    # Wear towards an unfinished iteration is not saved. Empty: nothing is kept.
    state_file: ""
    # header.frame_id of the published OorProfile messages.
    frame_id: wheel
    # Simulation mode: drop the rest of a block that completes a wheel's iteration (each
    # iteration its own run, as polywear predict; true in the suite of polywear predict
    # --over-ros with vehicle_dynamics iteration_mode). false: a continuous run's wear after
    # the boundary starts the next iteration.
    reset_after_iteration: false
    # Republish every wheel's latest OorProfile (same stamp and iteration) this often, s:
    # vehicle_dynamics subscribes /polywear/oor VOLATILE (it matches volatile and latching
    # publishers), so a late vehicle_dynamics gets the profiles within one period
    # (docs/decisions.md D30). 1 s is under vehicle_dynamics' oor_wait_s (2 s). 0: only on a
    # change.
    profile_period_s: 1.0
    # ---- measured mode only (same meaning and defaults as in config/monitor.yaml; the
    # ---- simulation mode ignores them). max_order and nominal_radius_m above apply too.
    # Channel -> wheel[:radius_m]; empty: axle<N>_<left|right>_z -> <N>L / <N>R.
    channel_map: []
    # Revolutions per synchronous average and new revolutions between estimates.
    # # assumption: as config/monitor.yaml (16 turns, about 3.2 s at 70 km/h; 50 % overlap).
    window_revolutions: 16
    hop_revolutions: 8
    # Window split when a block starts more than this many sample periods off (gap, overlap).
    gap_tolerance: 0.5
    # Angle-domain points per turn (>= 4 max_order) and the SNR an order needs, dB.
    samples_per_revolution: 256
    min_snr_db: 10.0
    # Rolling angle of each axle: auto = the axle encoder (sensor_msgs/JointState) when it
    # covers the window, else found in the vibration itself (no exact radius or speed needed);
    # speed = speed / nominal radius (needs both to about 1e-4): docs/decisions.md D22.
    rotation_source: auto
    # Search band around speed / nominal radius. # assumption: +-7 % covers the radius over a
    # wheel's life (0.575-0.625 m is -8 %..0 % of the new wheel; the nominal is set to the
    # fleet's mid-life radius in practice) and a speed signal off by up to 2 %.
    rotation_prior_tolerance: 0.07
    # Accuracy of the speed signal (+-), relative. # assumption: GNSS, radar and tacho speeds
    # are off by 0.5-2 %; the sleeper-passing line is looked for within 1.5 times this, and
    # without it the effective radius carries this uncertainty.
    speed_signal_tolerance: 0.02
    # A window whose speed changes by less than this calibrates the speed signal on the
    # sleeper-passing line; while the speed changes more, the line's phase also drifts with
    # the track's response (its group delay; measured on the locomotive model: a 1e-3 error
    # braking at 0.7 m/s^2), so the last calibration is used. # assumption: 0.5 %, twice the
    # spread a 0.2 % noisy speed signal shows in a steady window.
    speed_steady_change: 0.005
    # Group delay of the vehicle-track response, s: while the speed changes a line's phase
    # lags its excitation by this, so a rotation found in the vibration (and the sleeper line's
    # speed before any calibration) is uncertain by this times |dV/dt| / V (measured on the
    # locomotive model: 1.3e-3 braking at 0.7 m/s^2 near 10 m/s). # assumption: 50 ms, a P2
    # resonance of quality factor about 7 at 45 Hz.
    response_group_delay_s: 0.05
    # An axle's rotation is searched over the whole band every this many windows (1: every
    # window); in between the phase tracking starts from its previous lock (the comb search
    # skipped), and a window whose speed moved by more than speed_steady_change from the
    # lock's is searched in full. # assumption: 4 windows (about 6 s at 70 km/h, hop 8
    # revolutions) bounds how long a wrong lock that passes the lock tests can last, at a
    # quarter of the full searches' cost: docs/decisions.md D27 (round 2).
    rotation_full_search_every: 4
    # Wheel-locked power over its noise needed to report a rotation, dB. # assumption: 10 dB,
    # the min_snr_db of an order; below it the rotation is unknown, never a guess.
    rotation_min_lock_db: 10.0
    # Sleeper spacing, m: seed Table 7-1 (0.6 m); its passing line is not a wheel order.
    sleeper_spacing_m: 0.6
    # Encoder joints 'joint=axle'; empty: joints named axle<N> or axle<N>_joint.
    encoder_joint_map: []
    # Encoder samples further apart than this inside a window: not used, s. # assumption:
    # encoders publish at 50-200 Hz; 0.5 s is a dropout, not jitter.
    encoder_max_gap_s: 0.5
    # FRF of axle-box acceleration per OOR: model (linearized dynamics of model_config) or
    # analytic_sdof (test/diagnostic oscillator frf_f0_hz, frf_zeta; not a vehicle).
    frf_kind: model
    model_config: config/locomotive.yaml
    # oor: the same OOR on every model wheel; per_wheel: the wheel alone (config/monitor.yaml).
    frf_excitation: oor
    model_wheels: []
    # Model FRF cache: speed bin width, m/s, and frequency step, Hz.
    frf_speed_bin_mps: 0.5
    frf_df_hz: 0.25
    frf_f0_hz: 80.0
    frf_zeta: 0.2
