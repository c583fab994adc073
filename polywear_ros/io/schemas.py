"""Parameter schemas of every node (one place; read by the nodes, the CLI and the README).

Each schema is a tuple of :class:`~polywear_ros.io.config.ParamSpec`. The nodes declare exactly
these parameters with these descriptions and ranges; the CLI validates parameter files with them.
:data:`CROSS_CHECKS` holds the constraints between parameters, checked at start with them.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import pairwise
from typing import Any

from polywear_ros.io.config import CrossCheck, ParamSpec
from polywear_ros.physics.excitation.roughness import ROUGHNESS_SOURCES
from polywear_ros.physics.excitation.spectra import SPECTRA

__all__ = [
    "BAG_RECORD",
    "BAG_REPLAY",
    "CONTACT_WEAR",
    "CROSS_CHECKS",
    "MONITOR",
    "OOR_ESTIMATOR",
    "OPERATING_HARDNESS",
    "OPERATING_RESISTANCE",
    "OPERATING_ROUTE_SECTION",
    "OPERATING_SPEED_PROFILE",
    "OPERATING_TOP",
    "RAIL_ROUGHNESS",
    "SCHEMAS",
    "TRACK_EXCITATION",
    "VEHICLE_DYNAMICS",
    "VEHICLE_ID",
]

#: Every node's vehicle: the hardware_id of its /diagnostics statuses (``<vehicle_id>`` or
#: ``<vehicle_id>/<wheel or channel>``), so that two vehicles' suites on one graph stay apart.
#: "vehicle" is a placeholder for a single-vehicle graph; a fleet gives each suite its own.
VEHICLE_ID = ParamSpec(
    "vehicle_id",
    "str",
    "vehicle",
    "The vehicle the node serves: hardware_id of its /diagnostics statuses "
    "(vehicle, or vehicle/wheel, vehicle/channel), and the monitor's vehicle in the "
    "condition store.",
)

BAG_REPLAY: tuple[ParamSpec, ...] = (
    ParamSpec(
        "bag_path", "str", "", "Path of the rosbag2 bag to replay (folder or .mcap/.db3 file)."
    ),
    ParamSpec(
        "rate",
        "float",
        1.0,
        "Replay rate, bag seconds per wall-clock second (like ros2 bag play --rate).",
        minimum=0.01,
        maximum=1000.0,
    ),
    ParamSpec("loop", "bool", False, "Start again from the beginning when the bag ends."),
    ParamSpec(
        "start_offset_s", "float", 0.0, "Skip this many seconds from the bag start, s.", minimum=0.0
    ),
    ParamSpec("topics", "str_list", [], "Replay only these topics (empty: all topics)."),
    ParamSpec("remap", "str_list", [], "Topic remappings 'from:=to', applied to bag topics."),
    ParamSpec(
        "publish_clock", "bool", False, "Publish the bag time on /clock (rosgraph_msgs/Clock)."
    ),
    ParamSpec(
        "clock_rate_hz",
        "float",
        100.0,
        "Rate of /clock messages, Hz.",
        minimum=0.1,
        maximum=10000.0,
    ),
    ParamSpec(
        "wait_for_subscribers",
        "int",
        1,
        "Wait until every replayed topic has at least this "
        "many subscribers before the first message (0: do not wait).",
        minimum=0,
        maximum=1000,
    ),
    ParamSpec(
        "wait_timeout_s",
        "float",
        30.0,
        "Give up waiting for subscribers after this long and exit with an error, s.",
        minimum=0.0,
    ),
    ParamSpec(
        "subscriber_settle_s",
        "float",
        0.5,
        "After the subscribers are seen, wait this long before the first message, s. DDS "
        "discovery is two-sided: a publisher can count a subscription before that subscription "
        "has matched the publisher, and a best-effort subscriber (the sensor inputs) loses "
        "what is sent in that gap.",
        minimum=0.0,
        maximum=60.0,
    ),
    ParamSpec(
        "ack_timeout_s",
        "float",
        10.0,
        "At the end, wait this long for reliable subscribers to acknowledge every message, s.",
        minimum=0.0,
    ),
    ParamSpec(
        "timing_log",
        "str",
        "",
        "If set, write a CSV of scheduled and actual publish times "
        "(bag_time_ns, scheduled_wall_s, publish_wall_s) for timing benchmarks.",
    ),
    VEHICLE_ID,
)

BAG_RECORD: tuple[ParamSpec, ...] = (
    ParamSpec("output", "str", "", "Folder of the bag to write (must not exist yet)."),
    ParamSpec(
        "storage", "str", "mcap", "Storage plugin of the written bag.", choices=("mcap", "sqlite3")
    ),
    ParamSpec(
        "topics",
        "str_list",
        [],
        "Topics to record (empty: every topic discovered whose "
        "type is known, like ros2 bag record --all).",
    ),
    ParamSpec(
        "discovery_period_s",
        "float",
        0.2,
        "How often to look for new topics, s.",
        minimum=0.01,
        maximum=60.0,
    ),
    ParamSpec(
        "max_duration_s", "float", 0.0, "Stop after this long, s (0: until SIGINT).", minimum=0.0
    ),
    ParamSpec("max_messages", "int", 0, "Stop after this many messages (0: no limit).", minimum=0),
    ParamSpec(
        "flush_period_s",
        "float",
        1.0,
        "Put what was recorded on disk this often, s (a whole MCAP chunk with its CRC, or a "
        "sqlite3 commit): a killed recorder loses at most this much (polywear bag reindex "
        "recovers the rest); 0: only every 1 MiB.",
        minimum=0.0,
        maximum=3600.0,
    ),
    VEHICLE_ID,
)

CONTACT_WEAR: tuple[ParamSpec, ...] = (
    ParamSpec(
        "model",
        "str",
        "kth",
        "Wear model (seed Table 4-1): brr (global only), kth (local only), usfd or zobory.",
        choices=("brr", "kth", "usfd", "zobory"),
    ),
    ParamSpec(
        "method",
        "str",
        "local",
        "Wear method: global (H = K* T gamma, Eq. 4-1) or local (h = K# tau xi, Eq. 4-2).",
        choices=("global", "local"),
    ),
    ParamSpec(
        "local_method",
        "int",
        1,
        "Local wear index: 1 = |tau| |xi| (Eq. 4-36), 2 = tau . xi (Eq. 4-37).",
        minimum=1,
        maximum=2,
    ),
    ParamSpec(
        "handling",
        "str",
        "average",
        "Local wear distribution: average (accumulate "
        "longitudinally, average laterally) or maximum (largest strip).",
        choices=("average", "maximum"),
    ),
    ParamSpec(
        "element_length",
        "str",
        "strip",
        "Local element length: strip (2 a(y) / nx, Eq. 4-19) or nominal (2 a / nx, Eq. 4-20).",
        choices=("strip", "nominal"),
    ),
    ParamSpec(
        "nx",
        "int",
        50,
        "FASTSIM elements along the rolling direction per strip.",
        minimum=1,
        maximum=1000,
    ),
    ParamSpec("ny", "int", 50, "FASTSIM strips across the contact patch.", minimum=1, maximum=1000),
    ParamSpec(
        "friction",
        "float",
        0.3,
        "Wheel-rail friction coefficient mu [-].",
        minimum=0.01,
        maximum=1.0,
    ),
    ParamSpec(
        "shear_modulus_pa",
        "float",
        8.1e10,
        "Combined shear modulus G of wheel and rail [Pa].",
        minimum=1.0e9,
        maximum=1.0e12,
    ),
    ParamSpec(
        "poisson_ratio",
        "float",
        0.3,
        "Poisson ratio [-]; gives Kalker's C11, C22, C23 "
        "when a ContactState carries none (empty kalker_c* arrays).",
        minimum=0.0,
        maximum=0.5,
    ),
    ParamSpec(
        "density_kgpm3",
        "float",
        7850.0,
        "Wheel material density rho [kg/m^3] (USFD, Zobory).",
        minimum=1000.0,
        maximum=20000.0,
    ),
    ParamSpec(
        "hardness_pa",
        "float",
        2.94e9,
        "Wheel material hardness H [Pa] (KTH).",
        minimum=1.0e8,
        maximum=1.0e11,
    ),
    ParamSpec(
        "bound",
        "str",
        "parabolic",
        "FASTSIM traction bound: parabolic (FASTSIM default) or elliptic (Hertz pressure).",
        choices=("parabolic", "elliptic"),
    ),
    ParamSpec(
        "regimes",
        "bool",
        True,
        "Apply the wear regimes of Table 4-1 (false: mild coefficient everywhere).",
    ),
    ParamSpec(
        "wear_constants_file",
        "str",
        "",
        "ROS 2 parameter file with a 'wear' block of "
        "model constants (config/wear_models.yaml); empty: the library's Table 4-1 "
        "defaults.",
    ),
    VEHICLE_ID,
)

OOR_ESTIMATOR: tuple[ParamSpec, ...] = (
    ParamSpec(
        "mode",
        "str",
        "simulation",
        "simulation: accumulate WearIncrement blocks and "
        "update each wheel's OOR (seed 3.2 prediction loop); measured: estimate each "
        "wheel's OOR from /polywear/axlebox/measured over a sliding window of revolutions "
        "(polywear_ros.programs.monitoring.pipeline) and publish it on /polywear/oor/estimated.",
        choices=("simulation", "measured"),
    ),
    ParamSpec(
        "revolutions_per_iteration",
        "int",
        5,
        "Wheel revolutions whose wear is averaged "
        "per iteration (seed 3.3.4: 1 is enough for OOR alone, about 1000 with random "
        "track irregularity).",
        minimum=1,
        maximum=1000000,
    ),
    ParamSpec(
        "amplification",
        "float",
        1.0e6,
        "Amplification coefficient k [-]: one iteration "
        "stands for k revolutions of the averaged wear, OOR_new = OOR - k W (seed 3.2.2; "
        "1e6 in 3.3.3, 1e4 with random track irregularity in 3.3.7).",
        minimum=0.0,
        maximum=1.0e12,
    ),
    ParamSpec(
        "max_order",
        "int",
        40,
        "Highest OOR order kept by the modified Fourier filter, "
        "and the length of order_level_db (seed 3.3.3 filters above 40).",
        minimum=1,
        maximum=32767,
    ),
    ParamSpec(
        "grid_size",
        "int",
        4096,
        "Points of the circumferential grid N (docs/conventions.md 5; must exceed 2 max_order).",
        minimum=16,
        maximum=65536,
    ),
    ParamSpec(
        "nominal_radius_m",
        "float",
        0.625,
        "Nominal wheel radius r0, m (seed Table 3-1); "
        "gives the circumference 2 pi r0 for the represented distance and CSV arc "
        "lengths.",
        minimum=0.1,
        maximum=2.0,
    ),
    ParamSpec(
        "initial_profile_csv",
        "str",
        "",
        "Measured OOR CSV (polywear_ros.physics.oor.profile."
        "load_oor_csv) used as the initial profile of every wheel without its own; empty: "
        "zeros.",
    ),
    ParamSpec(
        "initial_profiles",
        "str_list",
        [],
        "Per-wheel initial profiles as 'wheel_id=path.csv' entries (override initial_profile_csv).",
    ),
    ParamSpec(
        "csv_angle_unit",
        "str",
        "deg",
        "Angle column unit of the CSV files: deg, rad or m (arc length).",
        choices=("deg", "rad", "m"),
    ),
    ParamSpec(
        "csv_value_unit",
        "str",
        "um",
        "Radius deviation column unit of the CSV files.",
        choices=("m", "mm", "um"),
    ),
    ParamSpec(
        "csv_angle_direction",
        "str",
        "with_rolling",
        "Which way the CSV angle runs against the theta convention of docs/conventions.md 5.",
        choices=("with_rolling", "against_rolling"),
    ),
    ParamSpec(
        "wheels",
        "str_list",
        [],
        "Wheels whose initial (or resumed) profile is published "
        "at start-up (wheels in initial_profiles and in the state file are published "
        "anyway); wear of any other wheel id is accepted too.",
    ),
    ParamSpec(
        "state_file",
        "str",
        "",
        "NPZ file of the profiles and iteration counters, saved "
        "after every iteration and reloaded at start if present (resume); empty: no "
        "state is kept.",
    ),
    ParamSpec("frame_id", "str", "wheel", "header.frame_id of the published OorProfile."),
    ParamSpec(
        "reset_after_iteration",
        "bool",
        False,
        "Simulation mode: when a block completes "
        "a wheel's iteration, drop the rest of that block instead of starting the next "
        "iteration with it (each iteration is its own run, as in polywear predict and "
        "vehicle_dynamics iteration_mode).",
    ),
    ParamSpec(
        "profile_period_s",
        "float",
        1.0,
        "Simulation mode: republish every wheel's latest OorProfile this often, s (0: only on "
        "a change), so that a subscriber that joins late on a volatile subscription gets it.",
        minimum=0.0,
        maximum=3600.0,
    ),
    VEHICLE_ID,
)

MONITOR: tuple[ParamSpec, ...] = (
    ParamSpec(
        "estimate_in_monitor",
        "bool",
        True,
        "Estimate each wheel's OOR from "
        "/polywear/axlebox/measured in the monitor (pipeline of polywear_ros.programs.monitoring."
        "pipeline); a wheel with a recent OorProfile on /polywear/oor/estimated uses that "
        "instead.",
    ),
    ParamSpec(
        "channel_map",
        "str_list",
        [],
        "Channels to monitor as 'channel=wheel' or "
        "'channel=wheel:radius_m' (empty: every channel named axle<N>_<left|right>_z is "
        "wheel <N>L/<N>R with nominal_radius_m).",
    ),
    ParamSpec(
        "nominal_radius_m",
        "float",
        0.625,
        "Rolling radius of wheels without their own in channel_map, m (seed Table 3-1).",
        minimum=0.1,
        maximum=2.0,
    ),
    ParamSpec(
        "window_revolutions",
        "int",
        16,
        "Wheel revolutions averaged per estimate (synchronous average).",
        minimum=2,
        maximum=100000,
    ),
    ParamSpec(
        "hop_revolutions",
        "int",
        8,
        "New revolutions between two estimates of a wheel.",
        minimum=1,
        maximum=100000,
    ),
    ParamSpec(
        "gap_tolerance",
        "float",
        0.5,
        "A block starting more than this many sample "
        "periods away from where the previous one ended splits the window.",
        minimum=0.0,
        maximum=1.0e6,
    ),
    ParamSpec(
        "max_order",
        "int",
        40,
        "Highest OOR order estimated (<= samples_per_revolution / 4).",
        minimum=1,
        maximum=1024,
    ),
    ParamSpec(
        "samples_per_revolution",
        "int",
        256,
        "Angle-domain points per wheel turn (even).",
        minimum=8,
        maximum=65536,
    ),
    ParamSpec(
        "min_snr_db",
        "float",
        10.0,
        "SNR an order needs to enter the reconstructed profile, run-out and dominant order, dB.",
        minimum=-100.0,
        maximum=200.0,
    ),
    ParamSpec(
        "rotation_source",
        "str",
        "auto",
        "Where each axle's rolling angle comes from: auto (the encoder when its JointState "
        "covers the window, else found in the vibration), encoder (only the encoder), search "
        "(always found in the vibration) or speed (speed / nominal radius integrated; needs "
        "both to about 1e-4).",
        choices=("auto", "encoder", "search", "speed"),
    ),
    ParamSpec(
        "rotation_prior_tolerance",
        "float",
        0.07,
        "Search band of the rotation rate around speed / nominal radius, relative (+-): the "
        "radius over its life (-4 %..+1 %) plus the speed signal's bias (+-2 %).",
        minimum=0.001,
        maximum=0.3,
    ),
    ParamSpec(
        "speed_signal_tolerance",
        "float",
        0.02,
        "Relative accuracy (+-) of the speed signal: the sleeper-passing line is looked for "
        "within 1.5 times it, and without that line the effective radius carries it as its "
        "uncertainty.",
        minimum=0.0001,
        maximum=0.2,
    ),
    ParamSpec(
        "speed_steady_change",
        "float",
        0.005,
        "A window whose speed changes by less than this (relative) calibrates the speed signal "
        "on the sleeper-passing line; windows with a larger change use the last calibration.",
        minimum=0.0001,
        maximum=0.5,
    ),
    ParamSpec(
        "response_group_delay_s",
        "float",
        0.05,
        "Largest group delay of the vehicle-track response (axle box per sleeper passing or per "
        "OOR), s: while the speed changes, a line's phase lags its excitation by this, so the "
        "rotation found in the vibration (and the sleeper line's speed, when no calibration is "
        "held) carries an uncertainty of this times |dV/dt| / V.",
        minimum=0.0,
        maximum=1.0,
    ),
    ParamSpec(
        "rotation_full_search_every",
        "int",
        4,
        "Every this many windows an axle's rotation is searched over the whole band even when "
        "its previous lock holds (1: always): the windows in between start the phase tracking "
        "from the previous lock; a wrong lock that keeps passing the lock tests lasts at most "
        "this many windows. A window whose speed differs from the previous lock's by more than "
        "speed_steady_change is searched in full too.",
        minimum=1,
        maximum=1000,
    ),
    ParamSpec(
        "rotation_min_lock_db",
        "float",
        10.0,
        "Wheel-locked power the rotation search needs over its noise to report a rotation, dB "
        "(below: the axle's rotation and effective radius are unknown and no estimate is made).",
        minimum=0.0,
        maximum=100.0,
    ),
    ParamSpec(
        "sleeper_spacing_m",
        "float",
        0.6,
        "Sleeper spacing, m: the sleeper-passing line V / spacing and its harmonics are kept "
        "out of the rotation search (0: no track line is known).",
        minimum=0.0,
        maximum=10.0,
    ),
    ParamSpec(
        "encoder_joint_map",
        "str_list",
        [],
        "sensor_msgs/JointState joints of the axle encoders as 'joint=axle' (empty: a joint "
        "named axle<N> or axle<N>_joint is axle N).",
    ),
    ParamSpec(
        "encoder_max_gap_s",
        "float",
        0.5,
        "Longest gap between two encoder samples inside a window, s; a larger gap (or no "
        "encoder data) makes the window fall back to the search (rotation_source auto).",
        minimum=0.001,
        maximum=60.0,
    ),
    ParamSpec(
        "frf_kind",
        "str",
        "model",
        "FRF of axle-box acceleration per OOR: model (the "
        "dynamics model of model_config, linearized) or analytic_sdof (test/diagnostic "
        "oscillator frf_f0_hz, frf_zeta; not a vehicle model).",
        choices=("model", "analytic_sdof"),
    ),
    ParamSpec(
        "model_config",
        "str",
        "config/locomotive.yaml",
        "Dynamics parameter file "
        "of the FRF (polywear_ros.physics.dynamics.load_model): absolute, relative to the working "
        "directory, else to the package share folder.",
    ),
    ParamSpec(
        "frf_excitation",
        "str",
        "oor",
        "FRF of a wheel inverted alone (no partner "
        "mapped; wheels mapped together are inverted jointly through the per-wheel FRF "
        "matrix): oor, the same OOR on every model wheel ('oor'); per_wheel, only the "
        "wheel itself ('oor_<wheel>').",
        choices=("oor", "per_wheel"),
    ),
    ParamSpec(
        "model_wheels",
        "str_list",
        [],
        "Model wheel standing for a monitored wheel, "
        "'2L=1L' (default: the same id, else the same side of axle ((N-1) mod "
        "n_axles) + 1).",
    ),
    ParamSpec(
        "frf_speed_bin_mps",
        "float",
        0.5,
        "Width of the speed bins the model FRF is computed for (once per bin, at its centre), m/s.",
        minimum=0.01,
        maximum=50.0,
    ),
    ParamSpec(
        "frf_df_hz",
        "float",
        0.25,
        "Frequency step of the cached model FRF grid, Hz (orders are interpolated on it).",
        minimum=0.001,
        maximum=50.0,
    ),
    ParamSpec(
        "frf_f0_hz",
        "float",
        80.0,
        "analytic_sdof only: natural frequency, Hz.",
        minimum=0.1,
        maximum=10000.0,
    ),
    ParamSpec(
        "frf_zeta", "float", 0.2, "analytic_sdof only: damping ratio.", minimum=0.001, maximum=10.0
    ),
    ParamSpec(
        "depot_runout_limit_m",
        "float",
        2.0e-4,
        "Depot re-profiling run-out limit, m (seed 5.3: 0.2 mm).",
        minimum=1.0e-6,
        maximum=5.0e-3,
    ),
    ParamSpec(
        "warn_fraction",
        "float",
        0.8,
        "WARN from this fraction of a limit.",
        minimum=0.01,
        maximum=0.99,
    ),
    ParamSpec(
        "hysteresis",
        "float",
        0.05,
        "A level clears only below threshold x (1 - hysteresis).",
        minimum=0.0,
        maximum=0.9,
    ),
    ParamSpec(
        "limits_file",
        "str",
        "",
        "Order/speed limits file (CSV or YAML, schema of "
        "polywear_ros.programs.monitoring.limits); empty: the depot limit only.",
    ),
    ParamSpec(
        "limits_interpolation",
        "str",
        "linear",
        "Order limits between the file's speeds.",
        choices=("linear", "nearest"),
    ),
    ParamSpec(
        "online_calibration",
        "bool",
        True,
        "Re-calibrate the model FRF (track vertical stiffness and damping) from the monitor's "
        "own steady-speed blocks and swap it in when the fit is informative "
        "(polywear_ros.programs.monitoring.calibrate.OnlineCalibration, docs/decisions.md D40); "
        "frf_kind model only.",
    ),
    ParamSpec(
        "online_calibration_first_s",
        "float",
        10.0,
        "Seconds of steady-speed data before the first online fit.",
        minimum=1.0,
        maximum=3600.0,
    ),
    ParamSpec(
        "online_calibration_interval_s",
        "float",
        600.0,
        "Seconds of data between two online fits (each costs a few seconds of CPU).",
        minimum=1.0,
        maximum=1.0e6,
    ),
    ParamSpec(
        "intervals",
        "bool",
        True,
        "Give every estimate a run-out and per-order level interval from the noise and the "
        "model's remaining uncertainty (polywear_ros.programs.monitoring.uncertainty, "
        "docs/decisions.md D44).",
    ),
    ParamSpec(
        "interval_confidence",
        "float",
        0.9,
        "Two-sided confidence of the intervals (0.9: 5 % below, 5 % above).",
        minimum=0.5,
        maximum=0.999,
    ),
    ParamSpec(
        "interval_samples",
        "int",
        200,
        "Draws of the noise and the model parameters per estimate.",
        minimum=20,
        maximum=10000,
    ),
    ParamSpec(
        "interval_prior_range",
        "float",
        0.3,
        "Without a calibration: the track's vertical stiffness and damping are taken as "
        "uniform within 1 +- this of the model's values (the issue's +-30 %).",
        minimum=0.01,
        maximum=0.9,
    ),
    ParamSpec(
        "alert_policy",
        "str",
        "upper_warn",
        "upper_warn: ERROR when the estimate reaches a limit, WARN when the interval's upper "
        "bound reaches warn_fraction of it; interval: ERROR only when the lower bound reaches "
        "the limit, WARN as upper_warn; point: the estimate against both (docs/decisions.md "
        "D45).",
        choices=("upper_warn", "interval", "point"),
    ),
    ParamSpec(
        "fault_detection",
        "bool",
        True,
        "Check every channel's block for sensor faults (clipping, dropout, spikes, frozen, "
        "dead, wrong gain or polarity) before the windows; faulty data are repaired or left "
        "out (polywear_ros.programs.monitoring.faults).",
    ),
    ParamSpec(
        "sensor_range_mps2",
        "float",
        0.0,
        "Measuring range of the axle-box accelerometers, m/s^2 (a sample at it is clipped); "
        "0: unknown, flat tops only.",
        minimum=0.0,
        maximum=1.0e6,
    ),
    ParamSpec(
        "stale_timeout_s",
        "float",
        60.0,
        "A wheel without data for this long is STALE, s.",
        minimum=0.1,
        maximum=1.0e6,
    ),
    ParamSpec(
        "alert_period_s",
        "float",
        5.0,
        "Every wheel's alert is published again at this period, s (and at once on a change).",
        minimum=0.1,
        maximum=3600.0,
    ),
    ParamSpec(
        "alert_log",
        "str",
        "",
        "JSONL file every alert is appended to (fsync per line) "
        "and the last state of every wheel is reloaded from at start; empty: none.",
    ),
    ParamSpec(
        "log_changes_only", "bool", False, "Write only alerts whose level changed to alert_log."
    ),
    # the alert log's bounds and full-disk backlog (issue 15, docs/decisions.md D42)
    ParamSpec(
        "alert_log_max_bytes",
        "int",
        10_000_000,
        "Size at which alert_log is renamed <log>.1 and a new file started (with the last "
        "state of every wheel), bytes; 0: never. 10 MB: some 20 000 alerts of ~500 bytes.",
        minimum=0,
        maximum=10_000_000_000,
    ),
    ParamSpec(
        "alert_log_max_age_s",
        "float",
        0.0,
        "Age of alert_log (alert time since its first line) at which it is rotated, s; "
        "0: never (size only).",
        minimum=0.0,
        maximum=1e9,
    ),
    ParamSpec(
        "alert_log_keep",
        "int",
        5,
        "Rotated alert logs kept (<log>.1 newest .. <log>.<keep>); 0: none kept.",
        minimum=0,
        maximum=1000,
    ),
    ParamSpec(
        "alert_log_backlog_lines",
        "int",
        10000,
        "Alert-log lines kept in memory while the disk refuses writes (full disk), retried on "
        "every new alert and every alert_period_s; beyond, the oldest are dropped and counted "
        "(about 5 MB at 10000).",
        minimum=1,
        maximum=1_000_000,
    ),
    ParamSpec(
        "history_max_points",
        "int",
        2000,
        "Estimates per wheel kept in memory for the forecast (the oldest dropped beyond); "
        "at least forecast_min_points.",
        minimum=2,
        maximum=1_000_000,
    ),
    # the condition store (issue 13, docs/decisions.md D34)
    ParamSpec(
        "store_url",
        "str",
        "",
        "Condition store the estimates are written to and the wheels' history since their "
        "last re-profiling is read from at start (sqlite:///file, a file, postgresql://...); "
        "empty: none.",
    ),
    # vehicle_id (VEHICLE_ID, every node's) keys the store's estimates
    ParamSpec(
        "odometer_start_km",
        "float",
        0.0,
        "Vehicle odometer at the blocks' distance_m 0, km (the store's odometer).",
        minimum=0.0,
        maximum=1e8,
    ),
    ParamSpec(
        "forecast_model",
        "str",
        "exponential",
        "Run-out trend of the distance-to-limit forecast.",
        choices=("exponential", "linear"),
    ),
    ParamSpec(
        "forecast_min_points",
        "int",
        3,
        "Fewest estimates since re-profiling for a forecast.",
        minimum=2,
        maximum=100000,
    ),
    ParamSpec(
        "forecast_window_m",
        "float",
        1.0e7,
        "The forecast fits the estimates of this last distance since re-profiling, m (at "
        "least forecast_min_points; 1e7 m = 10,000 km, docs/decisions.md D34: growth slows, "
        "a fit over the whole history crosses the limit too early).",
        minimum=1.0,
        maximum=1.0e12,
    ),
    ParamSpec(
        "reprofile_drop_fraction",
        "float",
        0.5,
        "A run-out below this fraction of the "
        "history's largest is a re-profiling: the forecast history restarts.",
        minimum=0.0,
        maximum=1.0,
    ),
    ParamSpec(
        "comparison_window_s",
        "float",
        2.0,
        "Seconds of measured and simulated acceleration compared per channel, s.",
        minimum=0.01,
        maximum=3600.0,
    ),
    ParamSpec(
        "comparison_speed_tolerance",
        "float",
        0.05,
        "Largest relative speed difference of a measured and a simulated record compared.",
        minimum=0.0,
        maximum=1.0,
    ),
    ParamSpec(
        "comparison_f_min_hz",
        "float",
        5.0,
        "Lowest one-third octave band edge of the comparison, Hz.",
        minimum=0.1,
        maximum=10000.0,
    ),
    # the reference of the comparison (docs/decisions.md D41)
    ParamSpec(
        "comparison_reference",
        "str",
        "track_class",
        "Reference of the comparison: track_class (round/healthy wheels simulated by the monitor "
        "on the track class below, mean and spread over random tracks, cached per speed bin) or "
        "simulated_topic (the blocks on /polywear/axlebox/simulated, e.g. vehicle_dynamics).",
        choices=("track_class", "simulated_topic"),
    ),
    ParamSpec(
        "reference_track_spectrum",
        "str",
        "fra5",
        "Long-wave vertical irregularity spectrum of the reference's tracks.",
        choices=SPECTRA,
    ),
    ParamSpec(
        "reference_roughness_offset_db",
        "float",
        5.0,
        "Centre of the reference's rail roughness range, dB over the ISO 3095 limit.",
        minimum=-20.0,
        maximum=40.0,
    ),
    ParamSpec(
        "reference_roughness_range_db",
        "float",
        10.0,
        "Full width of the reference's roughness range, dB (the seeds spread evenly over it).",
        minimum=0.0,
        maximum=40.0,
    ),
    ParamSpec(
        "reference_parameter_spread",
        "float",
        0.3,
        "Relative range of the track's and the primary suspension's vertical stiffness and "
        "damping over the reference's seeds (Latin hypercube; 0: the nominal model).",
        minimum=0.0,
        maximum=0.9,
    ),
    ParamSpec(
        "reference_healthy_runout_m",
        "float",
        3.0e-5,
        "Radius run-out of the reference's healthy wheels, m (orders 1-40 as 1/O; 0: round).",
        minimum=0.0,
        maximum=1.0e-3,
    ),
    ParamSpec(
        "reference_seeds", "int", 8, "Random tracks of the reference.", minimum=2, maximum=1000
    ),
    ParamSpec(
        "reference_duration_s",
        "float",
        4.0,
        "Simulated seconds per reference track, s (at least comparison_window_s).",
        minimum=0.1,
        maximum=600.0,
    ),
    ParamSpec(
        "reference_noise_rms_mps2",
        "float",
        0.05,
        "RMS of the band-limited sensor noise added to the reference, m/s^2.",
        minimum=0.0,
        maximum=100.0,
    ),
    ParamSpec(
        "reference_k_sigma",
        "float",
        3.5,
        "Upper edge of the reference spread in standard deviations (z above it: flagged).",
        minimum=0.1,
        maximum=100.0,
    ),
    ParamSpec(
        "reference_warm_speeds_kmh",
        "float_list",
        [],
        "Speeds whose reference bins the monitor simulates at start, km/h (e.g. the line speed).",
        minimum=1.0,
        maximum=400.0,
    ),
    ParamSpec(
        "reference_warm_sample_rate_hz",
        "float",
        5000.0,
        "Sample rate of the warmed references, Hz (the measured channels').",
        minimum=100.0,
        maximum=1.0e5,
    ),
    ParamSpec(
        "reference_speed_bin_width",
        "float",
        0.04,
        "Relative width of the reference's speed bins (one simulation per bin).",
        minimum=0.001,
        maximum=0.45,
    ),
    ParamSpec(
        "oor_topic_timeout_s",
        "float",
        0.0,
        "A wheel uses /polywear/oor/estimated "
        "instead of its own estimate while its last OorProfile is younger than this, s "
        "(0: stale_timeout_s).",
        minimum=0.0,
        maximum=1.0e6,
    ),
    ParamSpec("frame_id", "str", "wheel", "header.frame_id of the published alerts."),
    ParamSpec(
        "trusted_oor_publishers",
        "str_list",
        ["oor_estimator"],
        "Nodes whose OorProfiles may lower a wheel's level (name: in the monitor's namespace; "
        "/ns/name: fully qualified); a profile while any other node publishes the topic may "
        "only raise it (D50; a node name is not authentication, SROS2 is).",
    ),
    ParamSpec(
        "expected_publishers",
        "str_list",
        [
            "bag_replay",
            "oor_estimator",
            "vehicle_dynamics",
            "track_excitation",
            "contact_wear",
            "monitor",
        ],
        "Nodes expected to publish on the monitor's topics (as trusted_oor_publishers); any "
        "other publisher is a WARN on <node>: publishers (add a sensor driver's name, D50).",
    ),
    ParamSpec(
        "graph_check_period_s",
        "float",
        5.0,
        "Period of the check for unexpected publishers on the monitor's topics, s (0: off).",
        minimum=0.0,
        maximum=3600.0,
    ),
    VEHICLE_ID,
)

#: Parameters of the measured mode, the same as the monitor's estimation parameters (one
#: definition: the oor_estimator and the monitor run the same pipeline).
_MEASURED_MODE = (
    "channel_map",
    "window_revolutions",
    "hop_revolutions",
    "gap_tolerance",
    "samples_per_revolution",
    "min_snr_db",
    "rotation_source",
    "rotation_prior_tolerance",
    "speed_signal_tolerance",
    "speed_steady_change",
    "response_group_delay_s",
    "rotation_full_search_every",
    "rotation_min_lock_db",
    "sleeper_spacing_m",
    "encoder_joint_map",
    "encoder_max_gap_s",
    "frf_kind",
    "model_config",
    "frf_excitation",
    "model_wheels",
    "frf_speed_bin_mps",
    "frf_df_hz",
    "frf_f0_hz",
    "frf_zeta",
)
OOR_ESTIMATOR += tuple(p for p in MONITOR if p.name in _MEASURED_MODE)

TRACK_EXCITATION: tuple[ParamSpec, ...] = (
    ParamSpec(
        "spectrum",
        "str",
        "fra5",
        "Track irregularity spectrum.",
        choices=SPECTRA,
    ),
    ParamSpec(
        "include",
        "str_list",
        [],
        "Channels to generate among vertical, cross_level, "
        "alignment, gauge (empty: all the spectrum defines; china_trunk has no gauge).",
        choices=("vertical", "cross_level", "alignment", "gauge"),
    ),
    ParamSpec(
        "band_m",
        "float_list",
        [1.0, 50.0],
        "Wavelength band [shortest, longest], m.",
        minimum=0.001,
        maximum=10000.0,
    ),
    ParamSpec(
        "seed",
        "int",
        0,
        "Base seed of the random sample (the same seed gives the same track).",
        minimum=0,
        maximum=2**63 - 1,
    ),
    ParamSpec(
        "spacing_m",
        "float",
        0.05,
        "Distance between samples, m (at most half the shortest wavelength).",
        minimum=1.0e-4,
        maximum=10.0,
    ),
    ParamSpec(
        "length_m",
        "float",
        0.0,
        "Track length to cover, m (0: forever, repeating a sample of repeat_length_m).",
        minimum=0.0,
    ),
    ParamSpec(
        "repeat_length_m",
        "float",
        2000.0,
        "With length_m = 0, length of the sample "
        "that is repeated periodically (the random-phase sample is periodic, so the "
        "repetition is seamless), m.",
        minimum=1.0,
        maximum=1.0e6,
    ),
    ParamSpec(
        "block_length_m",
        "float",
        10.0,
        "Length of one published block, m.",
        minimum=1.0e-3,
        maximum=1.0e5,
    ),
    ParamSpec(
        "lookahead_m",
        "float",
        100.0,
        "Publish blocks up to this far ahead of the vehicle position, m.",
        minimum=0.0,
    ),
    ParamSpec(
        "speed_mps",
        "float",
        19.44,
        "Vehicle speed that advances the position with time "
        "(also the speed before the first speed message when follow_speed_topic), m/s.",
        minimum=0.0,
        maximum=200.0,
    ),
    ParamSpec(
        "follow_speed_topic",
        "bool",
        False,
        "Advance the position with the speed of "
        "/polywear/vehicle/speed (geometry_msgs/TwistStamped, twist.linear.x).",
    ),
    ParamSpec(
        "wait_for_subscribers",
        "int",
        1,
        "Wait until the topic has at least this many "
        "subscribers before the first block (0: do not wait).",
        minimum=0,
        maximum=1000,
    ),
    ParamSpec(
        "max_unacked_blocks",
        "int",
        100,
        "Wait for reliable subscribers to acknowledge "
        "every block after this many blocks (flow control).",
        minimum=1,
        maximum=1000,
    ),
    ParamSpec(
        "exit_when_done",
        "bool",
        True,
        "Exit (code 0) when length_m is covered and "
        "every block is acknowledged; false: keep running idle.",
    ),
    ParamSpec("frame_id", "str", "track", "header.frame_id of the published blocks."),
    VEHICLE_ID,
)

#: Rail roughness parameters shared by the track_excitation node and the demo-bag generator
#: (polywear_ros.physics.excitation.roughness.track_with_roughness).
RAIL_ROUGHNESS: tuple[ParamSpec, ...] = (
    ParamSpec(
        "rail_roughness",
        "str",
        "none",
        "Short-wave rail roughness added to both vertical rails (independent rails): none, "
        "iso3095 (the ISO 3095:2013 limit + rail_roughness_offset_db), csv_bands (band levels "
        "of rail_roughness_csv: wavelength_m, level in dB re 1 um) or csv_profile (a measured "
        "profile in rail_roughness_csv: distance in m, height in um, analysed into bands).",
        choices=ROUGHNESS_SOURCES,
    ),
    ParamSpec(
        "rail_roughness_offset_db",
        "float",
        0.0,
        "Roughness level over the ISO 3095 limit (or added to the CSV's levels), dB.",
        minimum=-20.0,
        maximum=40.0,
    ),
    ParamSpec(
        "rail_roughness_csv",
        "str",
        "",
        "CSV file of the csv_bands or csv_profile roughness (absolute or relative to the "
        "working directory).",
    ),
    ParamSpec(
        "rail_roughness_csv_units",
        "str_list",
        [],
        "Units of the CSV columns: [m|cm|mm] (wavelength) for csv_bands, [m|mm|um, m|mm|um] "
        "(distance, height) for csv_profile; empty: m, and m with um.",
        choices=("m", "cm", "mm", "um"),
    ),
    ParamSpec(
        "rail_roughness_band_m",
        "float_list",
        [0.01, 0.4],
        "Roughness bands [shortest, longest] nominal one-third octave centre wavelength, m "
        "(the ISO 3095 table: 0.00315 .. 0.4 m).",
        minimum=0.001,
        maximum=1.0,
    ),
    ParamSpec(
        "rail_roughness_spacing_m",
        "float",
        0.001,
        "Grid of the rough track, m (a divisor of the long-wave spacing, at most half the "
        "shortest band's edge wavelength).",
        minimum=1.0e-4,
        maximum=0.05,
    ),
    ParamSpec(
        "contact_semi_length_m",
        "float",
        0.0086,
        "Hertz contact semi-axis a in the rolling direction of the contact filter "
        "2 J1(ka)/(ka) applied to the roughness, m (0: no filter).",
        minimum=0.0,
        maximum=0.05,
    ),
)

TRACK_EXCITATION = TRACK_EXCITATION + RAIL_ROUGHNESS

VEHICLE_DYNAMICS: tuple[ParamSpec, ...] = (
    ParamSpec(
        "model_config",
        "str",
        "config/wheelset_table3_1.yaml",
        "Dynamics parameter file "
        "(polywear_ros.physics.dynamics.load_model): an absolute path, or relative to the working "
        "directory, else to the package share folder (share/polywear_ros).",
    ),
    ParamSpec(
        "speed_mps",
        "float",
        19.44,
        "Constant vehicle speed V, m/s (not used with a speed profile).",
        minimum=0.01,
        maximum=200.0,
    ),
    ParamSpec(
        "speed_profile_time_s",
        "float_list",
        [],
        "Speed profile V(t): knot times, s from the run's start, 0 first and strictly "
        "increasing, one per speed_profile_mps value; linear between the knots, the last "
        "speed held after the last (empty: the constant speed_mps).",
        minimum=0.0,
        maximum=1.0e6,
    ),
    ParamSpec(
        "speed_profile_mps",
        "float_list",
        [],
        "Speed profile V(t): the speed at each knot of speed_profile_time_s, m/s (empty: the "
        "constant speed_mps).",
        minimum=0.01,
        maximum=200.0,
    ),
    ParamSpec(
        "block_s",
        "float",
        0.1,
        "Simulated time per published block, s (rounded to whole output samples).",
        minimum=1.0e-3,
        maximum=60.0,
    ),
    ParamSpec("length_m", "float", 0.0, "Distance to simulate, m (0: until stopped).", minimum=0.0),
    ParamSpec(
        "dt_s",
        "float",
        1.0e-4,
        "Largest integration step, s (RK4 fixed step; reduced to divide the output period).",
        minimum=1.0e-7,
        maximum=1.0e-4,
    ),
    ParamSpec(
        "output_rate_hz",
        "float",
        5000.0,
        "Output sample rate of the contact and axle-box blocks, Hz (<= 1 / dt_s).",
        minimum=1.0,
        maximum=1.0e7,
    ),
    ParamSpec(
        "traction_torque_nm",
        "float",
        0.0,
        "Traction torque on each axle about +y, N m (> 0 tractive, < 0 braking).",
        minimum=-1.0e6,
        maximum=1.0e6,
    ),
    ParamSpec(
        "use_irregularity_topic",
        "bool",
        True,
        "Run on the track irregularity of "
        "/polywear/track/irregularity (a block is simulated only when the track covers "
        "it); false: a perfect track.",
    ),
    ParamSpec(
        "irregularity_margin_m",
        "float",
        1.0,
        "Track needed beyond both ends of a block's contact positions before it is simulated, m.",
        minimum=0.0,
        maximum=1000.0,
    ),
    ParamSpec(
        "realtime_factor",
        "float",
        0.0,
        "Pacing: simulated seconds per wall-clock second (0: as fast as possible; 1: real time).",
        minimum=0.0,
        maximum=1.0e6,
    ),
    ParamSpec(
        "revolutions_per_iteration",
        "int",
        5,
        "OOR update boundary: the newest "
        "OorProfile of a wheel takes effect when the wheel's rolling angle reaches the "
        "next multiple of this many revolutions (0: at the next block).",
        minimum=0,
        maximum=1000000,
    ),
    ParamSpec(
        "oor_wait_s",
        "float",
        2.0,
        "Before the first block, wait up to this long for "
        "the latched profile of a /polywear/oor publisher that is present, s (0: do not "
        "wait).",
        minimum=0.0,
        maximum=600.0,
    ),
    ParamSpec(
        "wait_for_subscribers",
        "int",
        1,
        "Wait until /polywear/contact has at least "
        "this many subscribers before the first block (0: do not wait).",
        minimum=0,
        maximum=1000,
    ),
    ParamSpec(
        "exit_when_done",
        "bool",
        True,
        "Exit (code 0) when length_m is simulated and "
        "every block is acknowledged; false: keep running idle.",
    ),
    ParamSpec(
        "stamp_origin",
        "str",
        "ros_time",
        "Header stamps: ros_time (the node's clock at "
        "the first block plus the simulated time) or zero (the simulated time itself).",
        choices=("ros_time", "zero"),
    ),
    ParamSpec("frame_id", "str", "vehicle", "header.frame_id of the published blocks."),
    ParamSpec(
        "iteration_mode",
        "bool",
        False,
        "Prediction-loop iterations (polywear predict "
        "--over-ros): every iteration is a new run from the static equilibrium at "
        "distance 0 with the latest OorProfile of every wheel (a perfect track); the "
        "settling_s lead-in is simulated, not published; then every wheel's samples "
        "over exactly revolutions_per_iteration revolutions are published (through the "
        "first sample at or past the end); the next run starts once every wheel has an "
        "OorProfile of a higher iteration. length_m and use_irregularity_topic are not "
        "used.",
    ),
    ParamSpec(
        "settling_s",
        "float",
        0.3,
        "iteration_mode: lead-in simulated and not "
        "published at the start of every run, s (as polywear predict).",
        minimum=0.0,
        maximum=60.0,
    ),
    ParamSpec(
        "iterations",
        "int",
        0,
        "iteration_mode: finish once every wheel's OorProfile "
        "has reached this iteration (0: until stopped).",
        minimum=0,
        maximum=1000000,
    ),
    VEHICLE_ID,
)

# The prediction scenario's ``operating`` section (polywear predict; docs/decisions.md D52;
# config/operating_profile_example.yaml). Each sub-mapping is validated with its schema by
# polywear_ros.programs.prediction.operating.operating_from_mapping.

#: ``operating`` itself (the sub-mappings below are its other keys).
OPERATING_TOP: tuple[ParamSpec, ...] = (
    ParamSpec(
        "radius_reduction",
        "bool",
        False,
        "Run iteration i with the wheel radius r0 minus the accumulated mean radial wear "
        "sum_(j<i) k_j mean(W^j) (mean over the wheels).",
    ),
    ParamSpec(
        "traction_torque_nm",
        "float",
        0.0,
        "Constant extra torque on each axle, N m, > 0 tractive (e.g. the 822 N m of the "
        "chapter 6 curve cases, docs/decisions.md), on top of the profile's and the "
        "resistance's torque.",
        minimum=-1.0e6,
        maximum=1.0e6,
    ),
)

#: ``operating.speed_profile`` (one mapping, or a list of them: one per iteration).
OPERATING_SPEED_PROFILE: tuple[ParamSpec, ...] = (
    ParamSpec(
        "distance_m",
        "float_list",
        [],
        "Track positions of the speed knots, m, from the iteration's run start (lead-in "
        "included), strictly increasing; constant acceleration between two knots.",
        minimum=0.0,
        maximum=1.0e8,
    ),
    ParamSpec(
        "speed_mps",
        "float_list",
        [],
        "Speed at each knot, m/s (the first holds before the first knot, the last after).",
        minimum=0.01,
        maximum=120.0,
    ),
)

#: ``operating.resistance``: w0 = A + B v + C v^2 in N/kN with v in km/h (Davis form).
OPERATING_RESISTANCE: tuple[ParamSpec, ...] = (
    ParamSpec("a_npkn", "float", 0.0, "Davis A, N per kN of weight.", minimum=0.0, maximum=50.0),
    ParamSpec("b_npkn_kmh", "float", 0.0, "Davis B, N/kN per km/h.", minimum=0.0, maximum=1.0),
    ParamSpec("c_npkn_kmh2", "float", 0.0, "Davis C, N/kN per (km/h)^2.", minimum=0.0, maximum=0.1),
)

#: One section of ``operating.route`` (a list, from x = 0; straight after the last).
OPERATING_ROUTE_SECTION: tuple[ParamSpec, ...] = (
    ParamSpec("length_m", "float", 1.0, "Section length, m.", minimum=0.01, maximum=1.0e8),
    ParamSpec(
        "radius_m",
        "float",
        0.0,
        "Radius of the circular part, m: > 0 left-hand, < 0 right-hand, 0 (or null) straight.",
        minimum=-1.0e6,
        maximum=1.0e6,
    ),
    ParamSpec("cant_m", "float", 0.0, "Cant of the circular part, m.", minimum=0.0, maximum=0.2),
    ParamSpec(
        "transition_m",
        "float",
        0.0,
        "Length of each transition (curvature and cant linear), m; locomotive only.",
        minimum=0.0,
        maximum=1.0e4,
    ),
)

#: ``operating.hardness``: H(theta) = H0 (1 + sum a_n cos(n theta + phi_n)) (seed 8.3).
OPERATING_HARDNESS: tuple[ParamSpec, ...] = (
    ParamSpec(
        "orders", "float_list", [], "Orders n of the variation (integers).", minimum=1, maximum=2047
    ),
    ParamSpec(
        "amplitudes",
        "float_list",
        [],
        "Relative amplitude a_n of each order (-), sum |a_n| < 1.",
        minimum=-0.99,
        maximum=0.99,
    ),
    ParamSpec(
        "phases_rad",
        "float_list",
        [],
        "Phase phi_n of each order, rad (empty: zeros).",
        minimum=-100.0,
        maximum=100.0,
    ),
)

#: Every node's schema by executable name.
SCHEMAS: dict[str, tuple[ParamSpec, ...]] = {
    "bag_replay": BAG_REPLAY,
    "bag_record": BAG_RECORD,
    "contact_wear": CONTACT_WEAR,
    "monitor": MONITOR,
    "oor_estimator": OOR_ESTIMATOR,
    "track_excitation": TRACK_EXCITATION,
    "vehicle_dynamics": VEHICLE_DYNAMICS,
}


def _measured(params: Mapping[str, Any]) -> bool:
    """The pipeline runs: the monitor always, the oor_estimator in measured mode."""
    return params.get("mode", "measured") == "measured"


def _simulation(params: Mapping[str, Any]) -> bool:
    return params.get("mode") == "simulation"


def _ascending_pair(values: Any) -> bool:
    return len(values) == 2 and values[0] < values[1]


#: Constraints between parameters, checked at start with the parameters themselves (by
#: :func:`polywear_ros.io.config.validate_parameters`, for every schema that has all of a
#: constraint's parameters; docs/decisions.md D49). Each is what the library would otherwise
#: refuse at the first message or block, after the node had started.
CROSS_CHECKS: tuple[CrossCheck, ...] = (
    CrossCheck(
        ("samples_per_revolution",),
        lambda p: p["samples_per_revolution"] % 2 == 0,
        "an even number of angle points per turn (the angle-domain resampling and its "
        "spectrum need M / 2 whole orders)",
        _measured,
    ),
    CrossCheck(
        ("max_order", "samples_per_revolution"),
        lambda p: p["max_order"] <= p["samples_per_revolution"] // 4,
        "max_order at most samples_per_revolution / 4 (the Nyquist order M / 2 with the "
        "anti-alias margin); raise samples_per_revolution",
        _measured,
    ),
    CrossCheck(
        ("hop_revolutions", "window_revolutions"),
        lambda p: p["hop_revolutions"] <= p["window_revolutions"],
        "hop_revolutions at most window_revolutions (consecutive windows overlap or touch; "
        "a larger hop would skip revolutions)",
        _measured,
    ),
    CrossCheck(
        ("history_max_points", "forecast_min_points"),
        lambda p: p["history_max_points"] >= p["forecast_min_points"],
        "history_max_points at least forecast_min_points (the forecast needs that many "
        "points of the kept history)",
    ),
    CrossCheck(
        ("reference_duration_s", "comparison_window_s"),
        lambda p: p["reference_duration_s"] >= p["comparison_window_s"],
        "reference_duration_s at least comparison_window_s (a reference track must hold one "
        "comparison window)",
    ),
    CrossCheck(
        ("grid_size", "max_order"),
        lambda p: p["grid_size"] > 2 * p["max_order"],
        "grid_size greater than 2 max_order (the circumferential grid must resolve the "
        "highest order kept)",
        _simulation,
    ),
    CrossCheck(
        ("band_m",),
        lambda p: _ascending_pair(p["band_m"]),
        "two wavelengths [shortest, longest], shortest < longest, m",
    ),
    CrossCheck(
        ("spacing_m", "band_m"),
        lambda p: p["spacing_m"] <= min(p["band_m"]) / 2.0,
        "spacing_m at most half the shortest wavelength of band_m (Nyquist: two samples per "
        "wavelength)",
        lambda p: len(p["band_m"]) > 0,
    ),
    CrossCheck(
        ("rail_roughness_band_m",),
        lambda p: _ascending_pair(p["rail_roughness_band_m"]),
        "two band centre wavelengths [shortest, longest], shortest < longest, m",
    ),
    CrossCheck(
        ("speed_profile_time_s", "speed_profile_mps"),
        lambda p: len(p["speed_profile_time_s"]) == len(p["speed_profile_mps"]),
        "one speed_profile_mps value per speed_profile_time_s knot",
    ),
    CrossCheck(
        ("speed_profile_time_s",),
        lambda p: (
            not p["speed_profile_time_s"]
            or (
                p["speed_profile_time_s"][0] == 0.0
                and all(b > a for a, b in pairwise(p["speed_profile_time_s"]))
            )
        ),
        "knot times starting at 0 and strictly increasing, s",
    ),
    CrossCheck(
        ("output_rate_hz", "dt_s"),
        lambda p: p["output_rate_hz"] * p["dt_s"] <= 1.0 + 1e-9,
        "output_rate_hz at most 1 / dt_s (one integration step per output sample at least)",
    ),
)
