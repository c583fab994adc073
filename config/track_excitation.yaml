# Node track_excitation: seeded rail irregularity in blocks ahead of the vehicle
# (docs/architecture.md 5.1). Ranges are those of polywear_ros/io/schemas.py TRACK_EXCITATION
# (checked before ROS starts).
track_excitation:
  ros__parameters:
    # fra1..fra6 | german_low | german_high | china_trunk (reference/track_spectra.md).
    # fra5: the seed's random-excitation case (3.3.7 "full FRA 5").
    spectrum: fra5
    # Channels among vertical, cross_level, alignment, gauge; [] = all the spectrum defines
    # (seed 3.3.7 "full FRA 5"); [vertical] gives its "only vertical FRA 5" case.
    include: []
    # Wavelength band [shortest, longest] of the long-wave irregularity, m: the library default
    # 1-50 m (assumption: the band of the seed's track spectra figures). At 70 km/h (19.44 m/s)
    # it excites 0.39-19.4 Hz only: not the P2 range (40-56 Hz needs 0.35-0.49 m), not the
    # sleeper passing (0.6 m, 32 Hz; a stiffness variation, not in this band) and none of the
    # OOR orders above 3. Shorter wavelengths come from the rail roughness below.
    band_m: [1.0, 50.0]
    # Base seed (integer >= 0). The same seed gives the same track; use another seed per
    # iteration for uncorrelated samples (seed 3.3.7).
    seed: 0
    # Sample spacing, m, <= half the shortest wavelength. 0.05 m: assumption, 20 samples per 1 m
    # wavelength, and 0.05 m / 19.44 m/s = 2.6 ms, finer than the dynamics' output at 300 Hz.
    spacing_m: 0.05
    # Track length, m (0 = forever). assumption: 2 km, a few minutes of running at 70 km/h.
    length_m: 2000.0
    # With length_m = 0: length of the sample repeated periodically, m (assumption: 40 times
    # the longest wavelength of the band, so the repetition period is far outside the band).
    repeat_length_m: 2000.0
    # Block length, m: 10 m = 200 samples per message at 0.05 m (assumption: small messages,
    # about 0.5 s of running at 70 km/h).
    block_length_m: 10.0
    # Publish this far ahead of the vehicle, m (assumption: more than a 4-axle locomotive's
    # length, so every wheelset has its rail under it).
    lookahead_m: 100.0
    # Vehicle speed, m/s: 70 km/h = 19.44 m/s, the seed's locomotive speed (4.4: "70 km/h for all scenarios").
    speed_mps: 19.44
    # Take the position from /polywear/vehicle/speed (TwistStamped) instead of speed_mps.
    follow_speed_topic: false
    # Subscribers to wait for before the first block (0 = do not wait).
    wait_for_subscribers: 1
    # Flow control: wait for acknowledgement after this many blocks (< the QoS depth of 1000).
    max_unacked_blocks: 100
    # Exit with code 0 when length_m is covered (with length_m > 0).
    exit_when_done: true
    # header.frame_id of the blocks.
    frame_id: track
    # --- Short-wave rail roughness (issue 12; docs/decisions.md D37, D38), added to both
    # vertical rails, the rails independent (seeds derived from `seed`).
    # none | iso3095 | csv_bands | csv_profile. Default none: the published track stays the
    # long-wave sample above, so existing runs and bags keep their results (D38). iso3095 with
    # offset 0 dB is a rail at the ISO 3095:2013 limit (the reference track of the TSI Noise:
    # a well-kept, ground line); real lines run 0-10 dB above it (issue 12).
    rail_roughness: none
    rail_roughness_offset_db: 0.0
    # csv_bands: wavelength_m,level_db (one-third octave centres, dB re 1 um); csv_profile:
    # distance_m,height_um (a measured rail profile, analysed into bands).
    rail_roughness_csv: ""
    # Units of the CSV columns: [m|cm|mm] for csv_bands, [distance, height] among m|mm|um for
    # csv_profile; []: m, and m with um.
    rail_roughness_csv_units: []
    # Bands [shortest, longest] nominal centre, m: the ISO 3095 table from 0.4 m (next to the
    # long-wave 1 m, covering P2 at 70 km/h) down to 0.01 m, past the contact filter's first
    # zero (14 mm for a = 8.6 mm; D37).
    rail_roughness_band_m: [0.01, 0.4]
    # Grid of the rough track, m: 10 points per 0.01 m (the dynamics interpolates linearly,
    # -0.3 dB at 0.01 m); a divisor of spacing_m. With roughness the blocks carry this grid
    # (block_length_m / 0.001 = 10000 points per message).
    rail_roughness_spacing_m: 0.001
    # Contact filter: Hertz semi-axis in the rolling direction, m. 8.6 mm: the locomotive's
    # patch at its 122 kN static wheel load (config/locomotive.yaml, MODELS.md). 0: no filter.
    contact_semi_length_m: 0.0086
