# Model locomotive: the seed's 4-axle electric locomotive (seed 5.4.1) on a co-running sleeper
# under every wheelset (track of seed 5.4.2). Read by polywear_ros.physics.dynamics.load_model. SI units;
# the unit is the last part of each name. Values the seed does not give are marked
# '# assumption: ... why plausible'; none of them was tuned to reproduce a modal frequency.
# Positions: x forward from the carbody centre, y left, heights above the rail top.
# Exponents carry a sign (3.0e+8): YAML 1.1 (PyYAML) reads 3.0e8 as a string.
# The masses add up to 99.49 t, i.e. a static wheel load of 122.0 kN (seed 5.4.4's 122 kN; the
# seed's "23 t axle load" would be 112.8 kN, see docs/decisions.md).
/**:
  ros__parameters:
    dynamics:
      model: locomotive
      gravity_mps2: 9.81
      carbody:
        mass_kg: 63034.0                # assumption: the rest of the 99.49 t (122 kN per wheel) after bogies, wheelsets, motors; "about 60 t" for a 4-axle electric locomotive
        ixx_kgm2: 1.0e+5                # assumption: m (W^2 + H^2)/12 of a 3.0 m x 3.0 m section
        iyy_kgm2: 1.9e+6                # assumption: about 0.8 of a uniform 20.8 m box (mass concentrated towards the centre)
        izz_kgm2: 1.8e+6                # assumption: as iyy, slightly less (the height is smaller than the length)
        cg_height_m: 1.9                # assumption: usual carbody centre of gravity of an electric locomotive
        cab_x_m: 8.9                    # assumption: driver's seat 1.5 m behind the end of a 20.8 m carbody
        cab_height_m: 1.6               # assumption: cab floor/seat level (output point only)
      bogie:
        mass_kg: 6800.0                 # assumption: welded frame with traction rods and brake gear, 6-8 t
        ixx_kgm2: 4.0e+3                # assumption: frame about 4.5 m x 2.5 m
        iyy_kgm2: 6.5e+3                # assumption
        izz_kgm2: 1.0e+4                # assumption: about ixx + iyy (a flat frame)
        cg_height_m: 0.75               # assumption: frame centre just above the axle height (0.625 m)
        half_distance_m: 5.5            # assumption: bogie centres 11 m apart on a 20.8 m locomotive
      wheelset:
        mass_kg: 3113.9                 # seed Figure 5-14 (flexible wheelset with the big gear, 3113.91 kg)
        ixx_kgm2: 1591.7                # seed Figure 5-14
        iyy_kgm2: 487.2                 # seed Figure 5-14
        izz_kgm2: 1591.7                # seed Figure 5-14
        radius_m: 0.625                 # seed 5.4.1
        contact_half_spacing_m: 0.75    # assumption: half the contact-point distance of standard gauge (about 1.5 m), as config/wheelset_table3_1.yaml
        half_wheelbase_m: 1.4           # assumption: 2.8 m bogie wheelbase, usual for a heavy-haul locomotive bogie
      motor:                            # axle-hung (nose-suspended) traction motor, nose towards the bogie centre
        mass_kg: 2600.0                 # assumption: about 1.2 MW asynchronous motor with gear case
        ixx_kgm2: 450.0                 # assumption: cylinder about 1.0 m in diameter and 1.2 m long
        iyy_kgm2: 350.0                 # assumption: m r^2 / 2 of that cylinder
        izz_kgm2: 450.0                 # assumption: as ixx
        cg_offset_m: 0.45               # assumption: centre of gravity 0.45 m from the axle towards the nose; about half the weight on the axle
        nose_offset_m: 0.95             # assumption: nose link 0.95 m from the axle
        bearing_half_spacing_m: 0.5     # assumption: suspension bearings 1.0 m apart on the axle
        bearing_kx_npm: 1.0e+9          # assumption: rolling suspension bearing with its housing, order 1e9 N/m per bearing
        bearing_ky_npm: 5.0e+8          # assumption: thrust side of the same bearings
        bearing_kz_npm: 1.0e+9          # assumption: as bearing_kx
        bearing_c_nspm: 2.0e+4          # assumption: little damping in a steel bearing and housing
        nose_kz_npm: 6.0e+6             # assumption: rubber nose suspension, 3-10 MN/m
        nose_cz_nspm: 2.0e+4            # assumption: rubber loss
        rotor_inertia_on_axle_kgm2: 250.0  # assumption: rotor about 12 kg m^2 through a gear ratio near 4.5 (12 * 4.5^2), as config/wheelset_table3_1.yaml
      primary:
        half_spacing_m: 1.0             # assumption: axle boxes 2 m apart, as config/wheelset_table3_1.yaml
        kx_npm: 3.6e+7                  # seed Table 3-1 (this locomotive's wheelset)
        ky_npm: 4.8e+6                  # seed Table 3-1
        kz_npm: 2.9e+6                  # seed Table 3-1
        cx_nspm: 0.0                    # assumption: not given; the creep forces damp x (as config/wheelset_table3_1.yaml)
        cy_nspm: 0.0                    # assumption: not given; the creep forces damp y
        cz_nspm: 4.0e+4                 # seed Table 3-1
      secondary:                        # flexicoil spring groups and dampers, one per bogie side
        half_spacing_m: 1.0             # assumption: springs on the side beams, 2 m apart
        height_m: 1.2                   # assumption: spring seats on the top of the side beams
        kx_npm: 2.5e+5                  # assumption: flexicoil shear stiffness (about 1 Hz carbody sway)
        ky_npm: 2.5e+5                  # assumption: as kx
        kz_npm: 1.2e+6                  # assumption: 129 mm static deflection per group, about 1.3 Hz carbody bounce
        cx_nspm: 2.5e+5                 # assumption: yaw (anti-hunting) damper
        cy_nspm: 3.0e+4                 # assumption: lateral damper
        cz_nspm: 4.0e+4                 # assumption: vertical damper
        cx_knee_mps: 0.04               # assumption: non-linear (bilinear) yaw damper, blow-off at 0.04 m/s
        cy_knee_mps: 0.1                # assumption: bilinear lateral damper, knee at 0.1 m/s
        cz_knee_mps: 0.1                # assumption: bilinear vertical damper, knee at 0.1 m/s
        cx_ratio: 0.1                   # assumption: damping above the knee / below it
        cy_ratio: 0.3                   # assumption
        cz_ratio: 0.3                   # assumption
      sleeper:
        mass_kg: 308.0                  # seed Table 3-1 / Table 7-1
        ixx_kgm2: 128.0                 # seed Table 7-1
      track:                            # per co-running sleeper (total under it)
        kz_npm: 3.0e+8                  # seed 5.4.2
        cz_nspm: 1.5e+5                 # seed 5.4.2
        ky_npm: 8.0e+8                  # seed 5.4.2
        cy_nspm: 2.0e+3                 # seed 5.4.2
        support_half_spacing_m: 0.75    # assumption: roll stiffness kz * 0.75^2, the form of seed Table 7-2
        sleeper_spacing_m: 0.6          # seed Table 7-1 (sleeper passing wavelength)
        sleeper_passing_eps: 0.05       # assumption: k(x) = kz (1 + eps cos(2 pi x / 0.6 m)); the seed gives no value; the static rail deflection above a sleeper and at mid-span differ by a few per cent on ballasted track
        sleeper_passing_phase_rad: 0.0  # assumption: a sleeper under the leading wheelset at the start
      contact:
        youngs_modulus_pa: 2.1e+11      # steel (seed Table 7-1)
        poisson_ratio: 0.3              # steel (seed Table 7-1)
        rail_crown_radius_m: 0.3        # CN60 crown radius 300 mm (docs/conventions.md section 7)
        wheel_transverse_radius_m: -1.0 # assumption: concave worn tread; a = 8.6 mm, b = 6.6 mm near 122 kN (Table 4-3, docs/conventions.md 7)
        conicity: 0.05                  # assumption: as config/wheelset_table3_1.yaml (1:20 tread)
        friction: 0.3                   # seed Table 4-3 (mu)
      flange:                           # flange contact (curves); inactive while |y_rel| < clearance, see docs/decisions.md
        clearance_m: 0.009              # assumption: lateral play of a worn wheelset in standard gauge before the flange touches (1435 mm gauge, 1353 mm back-to-back, flanges about 32 mm thick: about 9 mm per side)
        angle_deg: 70.0                 # assumption: flange flank angle of the usual wheel profiles (LM / S1002 about 68-70 deg)
        lateral_stiffness_npm: 5.0e+7   # assumption: lateral stiffness of the rail head under one wheel (rail bending, rotation on the fastenings), 2e7-1e8 N/m; the Hertz flange contact (about 1e9 N/m) is in series
        lateral_damping_nspm: 2.0e+4    # assumption: rail and pad loss in the lateral direction (a few per cent of critical with the wheelset mass)
        friction: 0.3                   # assumption: as contact.friction (seed Table 4-3), a dry flange
        radius_increase_m: 0.012        # assumption: rolling radius at the flange contact point over r0 (flange contact about 12 mm below the tread), drives the longitudinal flange slide
        slide_regularization_mps: 0.01  # assumption: numerical, Coulomb friction smoothed below 10 mm/s of sliding
