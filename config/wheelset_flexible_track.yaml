# Model wheelset_flexible_track: the Table 6-1 wheelset (values as config/wheelset_table6_1.yaml)
# on a section of ballasted track with beam rails on discrete sleepers, seed Table 7-1
# (polywear_ros.physics.dynamics.models.flexible_track). SI units; the unit is the last part of each name.
# Values not in Tables 6-1/7-1 are marked '# assumption: ... why plausible'.
# Exponents carry a sign (3.6e+7): YAML 1.1 (PyYAML) reads 3.6e7 as a string.
# Table 7-1 values the Euler-Bernoulli beams do not use: shear modulus 8.1e10 Pa, Poisson 0.3,
# torsion constant 3.85e-5 m^4, sleeper Iyy/Izz 10/128 kg m^2 (no rail torsion, no shear
# deformation, no sleeper pitch/yaw).
/**:
  ros__parameters:
    dynamics:
      model: wheelset_flexible_track
      gravity_mps2: 9.81
      wheelset:
        mass_kg: 4560.0                 # Table 6-1
        radius_m: 0.625                 # Table 6-1
        ixx_kgm2: 2822.0                # Table 6-1
        iyy_kgm2: 737.0                 # Table 6-1
        izz_kgm2: 2822.0                # Table 6-1
        contact_half_spacing_m: 0.75    # assumption: as config/wheelset_table6_1.yaml; also the rail seat position on the sleeper
      primary:
        preload_n: 8.99972e+4           # assumption: as config/wheelset_table6_1.yaml (static normal force 112.364 kN, seed Eq. 6-3)
        half_spacing_m: 1.0             # assumption: as config/wheelset_table6_1.yaml
        kx_npm: 3.6e+7                  # Table 6-1
        ky_npm: 4.8e+6                  # Table 6-1
        kz_npm: 2.9e+6                  # Table 6-1
        cx_nspm: 0.0                    # assumption: as config/wheelset_table6_1.yaml
        cy_nspm: 0.0                    # assumption: as config/wheelset_table6_1.yaml
        cz_nspm: 4.0e+4                 # Table 6-1
      contact:
        youngs_modulus_pa: 2.1e+11      # steel (seed Table 7-1)
        poisson_ratio: 0.3              # steel (seed Table 7-1)
        rail_crown_radius_m: 0.3        # CN60 crown radius 300 mm (docs/conventions.md section 7)
        wheel_transverse_radius_m: -1.0 # assumption: as config/wheelset_table6_1.yaml (a = 8.6 mm, b = 6.6 mm near 122 kN)
        conicity: 0.05                  # assumption: as config/wheelset_table6_1.yaml
        friction: 0.3                   # seed Table 4-3 (mu)
      drive:
        motor_inertia_kgm2: 250.0       # assumption: as config/wheelset_table6_1.yaml
      rail:
        density_kgpm3: 7850.0           # Table 7-1
        youngs_modulus_pa: 2.1e+11      # Table 7-1
        area_m2: 7.84e-3                # Table 7-1
        i_vertical_m4: 3.31e-5          # Table 7-1 Iyy (bending in the vertical plane; CN60 3217 cm^4)
        i_lateral_m4: 5.34e-6           # Table 7-1 Izz (bending in the horizontal plane; CN60 524 cm^4)
        damping_ratio: 0.01             # assumption: 1 % modal damping of the steel rail (the pads give the track damping)
        max_mode_frequency_hz: 2500.0   # assumption: modal truncation; rail modes to 2.5 kHz (the P1 mode is near 0.7 kHz, seed 7.4), stable with RK4 at dt = 1e-4 s
      pad:
        kz_npm: 1.2e+8                  # Table 7-1 (vertical)
        cz_nspm: 7.5e+4                 # Table 7-1 (vertical)
        ky_npm: 3.0e+7                  # Table 7-1 (lateral)
        cy_nspm: 6.0e+4                 # Table 7-1 (lateral)
      sleeper:
        mass_kg: 308.0                  # Table 7-1
        ixx_kgm2: 128.0                 # Table 7-1
        spacing_m: 0.6                  # Table 7-1
      ballast:
        kz_npm: 1.5e+8                  # Table 7-1, assumption: per rail seat (pad and ballast in series then give 2 x 157 MN/m under a wheelset, near the Table 7-2 equivalent 350 MN/m)
        cz_nspm: 5.88e+4                # Table 7-1, per rail seat as kz
      track:
        kind: flexible                  # flexible (beams on sleepers) or rigid
        bays: 100                       # assumption: a 60 m section like seed 7.5 (2.5 s at 70 km/h is 48.6 m)
        beam_start_m: -6.0              # assumption: the contact starts 6 m (10 bays) inside the section, where the pinned end has no influence (e^(-beta x) < 1e-3)
      options:
        longitudinal_dof: true
