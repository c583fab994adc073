# Node monitor and `polywear analyze --config`: OOR of every wheel from axle-box acceleration,
# re-profiling alerts against run-out limits, distance-to-limit forecast, measured vs simulated.
# Ranges are those of polywear_ros/io/schemas.py MONITOR (checked before ROS starts).
# Exponents carry a sign (2.0e-4): YAML 1.1 (PyYAML) reads 2e-4 as a string.
monitor:
  ros__parameters:
    # Estimate the OOR here from /polywear/axlebox/measured. A wheel with a recent OorProfile
    # of the oor_estimator's measured mode (/polywear/oor/estimated) uses that instead.
    estimate_in_monitor: true
    # Channel -> wheel[:radius_m]; empty: axle<N>_<left|right>_z -> <N>L / <N>R (the channel
    # names of docs/conventions.md section 4 and config/convert_example.yaml).
    channel_map: []
    # Rolling radius, m: seed Table 3-1 (0.625 m, the 23 t locomotive's wheel).
    nominal_radius_m: 0.625
    # Revolutions per synchronous average. # assumption: 16 turns (about 3.2 s at 70 km/h) keep
    # the noise of the mean 12 dB below one turn's while the speed barely changes in the window.
    window_revolutions: 16
    # New revolutions between estimates. # assumption: half a window (50 % overlap).
    hop_revolutions: 8
    # Window split when a block starts more than this many sample periods off (gap, overlap).
    # # assumption: half a sample: stamps are exact to the nanosecond in bags and drivers.
    gap_tolerance: 0.5
    # Highest order: seed 3.3.3 and 5.3 work with orders up to 40.
    max_order: 40
    # Angle-domain points per turn (orders up to 64 resolved, 40 used): docs/decisions.md.
    samples_per_revolution: 256
    # SNR an order needs to count, dB (confidence 0.91): docs/decisions.md (monitoring).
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
    # FRF of axle-box acceleration per OOR: the dynamics model (linearized,
    # docs/architecture.md 4.6). analytic_sdof is a test/diagnostic oscillator (frf_f0_hz,
    # frf_zeta), not a vehicle.
    frf_kind: model
    # Dynamics model of the FRF: the seed's locomotive (chapter 5), the vehicle this suite
    # monitors; a single-wheelset file (config/wheelset_table3_1.yaml) may be given instead.
    model_config: config/locomotive.yaml
    # Wheels mapped together (the whole vehicle, or both wheels of an axle) are inverted jointly
    # through the matrix of per-wheel FRFs ('oor_<wheel>'). This chooses the FRF of a wheel
    # inverted alone: oor = the same OOR on every model wheel, per_wheel = the wheel alone.
    # # assumption: 'oor' - the measured OOR of both wheels of an axle are usually alike (seed
    # 5.3, Figure 5-11: 2L and 2R).
    frf_excitation: oor
    # Monitored wheel -> model wheel ('2L=1L'); empty: same id, else the same side of axle
    # ((N-1) mod n_axles) + 1 of the model (the single wheelset stands for every axle).
    model_wheels: []
    # Model FRF cache: one linearization per speed bin. # assumption: 0.5 m/s (1.8 km/h); the
    # FRF changes with speed mainly through f = V O / C, which is exact in the interpolation.
    frf_speed_bin_mps: 0.5
    # Frequency step of the cached FRF grid, Hz. # assumption: 0.25 Hz, well below the width of
    # the P2 resonance (several Hz at the damping of Table 3-1).
    frf_df_hz: 0.25
    # analytic_sdof only (tests): natural frequency, Hz, and damping ratio.
    frf_f0_hz: 80.0
    frf_zeta: 0.2
    # Depot re-profiling limit on the radius run-out, m: seed 5.3 (Figure 5-11), 0.2 mm.
    depot_runout_limit_m: 2.0e-4
    # WARN from 80 % of a limit. # assumption: leaves about a tenth of the re-profiling interval
    # (the order-19 growth of Table 5-1) to plan the depot visit.
    warn_fraction: 0.8
    # Hysteresis band: docs/decisions.md (monitoring), a level clears below 95 % of its threshold.
    hysteresis: 0.05
    # Order/speed limits (CSV or YAML: speed_kmh|speed_mps, order, runout_limit_m[, criterion]),
    # from the effects study (seed 5.4.4); empty: the depot limit alone.
    limits_file: ""
    limits_interpolation: linear
    # Online re-calibration of the model FRF (docs/decisions.md D40): after
    # online_calibration_first_s of steady-speed data, then every online_calibration_interval_s,
    # the track's vertical stiffness and damping are fitted to the axle-box PSD (rail roughness
    # of the ISO 3095 shape, level identified) and the FRF is swapped when the fit is
    # informative (1-sigma < 5 %, misfit < 3 dB); a smooth track leaves the model as it is.
    online_calibration: true
    online_calibration_first_s: 10.0
    online_calibration_interval_s: 600.0
    # Intervals on every estimate (docs/decisions.md D44): the noise of the synchronous
    # average and the FRF parameters' uncertainty (a calibration's widened covariance, else
    # the prior below) drawn interval_samples times; interval_confidence two-sided.
    intervals: true
    interval_confidence: 0.9
    interval_samples: 200
    # Without a calibration the track's vertical stiffness and damping are uniform within
    # +-30 % of the model's. # assumption: the issue's +-30 % (site, season, speed; D39).
    interval_prior_range: 0.3
    # Alert policy (docs/decisions.md D45): upper_warn, ERROR when the estimate reaches the
    # limit, WARN as soon as the interval's upper bound reaches warn_fraction of it (the wheel
    # may be near: a missed alarm is the worst failure); interval, ERROR only once the lower
    # bound reaches the limit (beyond doubt); point, the estimate alone.
    alert_policy: upper_warn
    # Sensor faults of the channels (docs/decisions.md D24): clipped, dropped-out, frozen and
    # dead blocks are left out (the window restarts), few spikes are interpolated, a channel
    # with a wrong gain or polarity gives no alert until it recovers; a frozen or dead
    # channel's wheel is STALE.
    fault_detection: true
    # Range of the accelerometers, m/s^2 (a sample at 99.9 % of it is clipped); 0: unknown,
    # clipping is found from flat tops alone. # assumption: unknown in general; axle-box
    # sensors are typically +-500 or +-1000 m/s^2 (50-100 g).
    sensor_range_mps2: 0.0
    # STALE after this long without data of a wheel, s. # assumption: a minute covers a stop at
    # a station without raising STALE at every halt shorter than that.
    stale_timeout_s: 60.0
    # Republish every wheel's alert this often, s (at once on a change).
    alert_period_s: 5.0
    # JSONL alert log (every alert, fsync per line), reloaded at start; empty: none.
    alert_log: ""
    log_changes_only: false
    # Bounds of the alert log (docs/decisions.md D42). An alert line is ~500 bytes, so 10 MB
    # is ~20 000 alerts (weeks of level changes, hours of every-update logging); the current
    # file starts with every wheel's last state, so it alone restores the monitor.
    alert_log_max_bytes: 10000000
    # 0: no rotation by age (size only); e.g. 86400.0 for a file per day of alert time.
    alert_log_max_age_s: 0.0
    alert_log_keep: 5
    # Full disk: lines kept in memory (~5 MB at 10 000), retried; beyond, counted as lost.
    alert_log_backlog_lines: 10000
    # Forecast points per wheel kept in memory (the newest): one estimate per hop, so 2000
    # cover 2000 x hop_revolutions x 2.9 m (a 0.46 m wheel) of running; a trend fit needs
    # forecast_min_points (a few); the fit costs O(points) per estimate.
    history_max_points: 2000
    # Condition store (docs/decisions.md D34): every estimate written there, each wheel's
    # history since its last re-profiling read at start so the forecast carries on across
    # restarts; empty: off (a node must not create a database wherever it is started; the
    # depot's store is chosen by whoever deploys it). Odometer = odometer_start_km + the blocks'
    # distance_m.
    store_url: ""
    vehicle_id: vehicle
    odometer_start_km: 0.0
    # Run-out trend of the forecast: exponential (docs/decisions.md: geometric growth of
    # polygonal wear, seed Eq. 3-2/3-3 and Table 5-1) or linear.
    forecast_model: exponential
    forecast_min_points: 3
    forecast_window_m: 10000000.0   # m: 10,000 km, the store's window too (D34: growth slows)
    # A run-out under half the largest since the last re-profiling is a re-profiling.
    # # assumption: re-profiling removes most of the run-out; estimates scatter by a few %.
    reprofile_drop_fraction: 0.5
    # Measured vs simulated: 2 s records (0.5 Hz Welch lines), speeds within 5 %.
    # # assumption: long enough for the one-third octave bands from 5 Hz.
    comparison_window_s: 2.0
    comparison_speed_tolerance: 0.05
    comparison_f_min_hz: 5.0
    # Reference of the comparison (docs/decisions.md D41): track_class simulates round wheels
    # (with a healthy wheel's 0.03 mm OOR) on 8 random tracks of the class below at the
    # measured speed, once per 4 % speed bin, and compares each band with the mean +- 3.5
    # standard deviations of those tracks' windows; simulated_topic uses vehicle_dynamics'
    # /polywear/axlebox/simulated blocks (one healthy run on a perfect track) as before.
    comparison_reference: track_class
    reference_track_spectrum: fra5
    # # assumption: the rail's roughness is not known to the monitor: a ground rail is near the
    # ISO 3095 limit, a rail with corrugation onset about 10 dB over it; 0-10 dB covers both.
    reference_roughness_offset_db: 5.0
    reference_roughness_range_db: 10.0
    # # assumption: track stiffness and damping vary by site and season and the primary
    # suspension drifts; known to about +-30 % (issue 12).
    reference_parameter_spread: 0.3
    # # assumption: a freshly turned wheel measures 0.01-0.03 mm run-out (config/demo.yaml).
    reference_healthy_runout_m: 3.0e-5
    reference_seeds: 8
    reference_duration_s: 4.0
    # # assumption: the demo generator's sensor noise (config/demo.yaml).
    reference_noise_rms_mps2: 0.05
    # 3.5 sigma one-sided: about 1 % chance that any of ~50 bands of a healthy window flags.
    reference_k_sigma: 3.5
    reference_speed_bin_width: 0.04
    # Reference bins simulated at start (km/h), e.g. the line speed; empty: on the first window.
    reference_warm_speeds_kmh: []
    reference_warm_sample_rate_hz: 5000.0
    # Use /polywear/oor/estimated for a wheel while its last profile is younger than this, s
    # (0: stale_timeout_s).
    oor_topic_timeout_s: 0.0
    frame_id: wheel
