# `make demo`: node monitor. The OOR comes from the oor_estimator (measured mode) on
# /polywear/oor/estimated; the monitor checks it against the limits, raises the alerts and
# compares the measured axle-box acceleration with vehicle_dynamics' healthy reference.
# Also the `polywear analyze` configuration of the demo's offline cross-check (the estimation
# parameters are the oor_estimator's of config/demo_oor_estimator.yaml).
monitor:
  ros__parameters:
    # The oor_estimator estimates; the monitor does not estimate a second time (two CPUs).
    estimate_in_monitor: false
    nominal_radius_m: 0.625
    window_revolutions: 16
    hop_revolutions: 8
    max_order: 40
    samples_per_revolution: 256
    min_snr_db: 10.0
    frf_kind: model
    model_config: config/locomotive.yaml
    frf_excitation: oor               # see config/demo_oor_estimator.yaml
    frf_speed_bin_mps: 0.5
    frf_df_hz: 0.25
    depot_runout_limit_m: 2.0e-4      # seed 5.3: 0.2 mm
    warn_fraction: 0.8
    # The demo is 40 s long: no wheel may turn STALE while it runs.
    stale_timeout_s: 120.0
    alert_period_s: 5.0
    comparison_window_s: 2.0
    comparison_speed_tolerance: 0.05
    comparison_f_min_hz: 5.0
    # The comparison's reference (docs/decisions.md D41): the monitor's track-class reference,
    # its 70 km/h bin simulated at start (about 5-10 s in a background thread) so that the 8 s
    # replay of the demo bag is compared from its first windows on.
    comparison_reference: track_class
    reference_warm_speeds_kmh: [70.0]
