# Model wheelset_cosleeper with the parameters of seed Table 6-1 (chapter 6): one rigid
# wheelset of a 23 t axle-load locomotive on a co-running sleeper. Read by
# polywear_ros.physics.dynamics.load_model. SI units; the unit is the last part of each name.
# Values not in Table 6-1 are marked '# assumption: ... why plausible'.
# Exponents carry a sign (3.6e+7): YAML 1.1 (PyYAML) reads 3.6e7 as a string.
/**:
  ros__parameters:
    dynamics:
      model: wheelset_cosleeper
      gravity_mps2: 9.81
      wheelset:
        mass_kg: 4560.0                 # Table 6-1
        radius_m: 0.625                 # Table 6-1
        ixx_kgm2: 2822.0                # Table 6-1
        iyy_kgm2: 737.0                 # Table 6-1
        izz_kgm2: 2822.0                # Table 6-1
        contact_half_spacing_m: 0.75    # assumption: half the contact-point distance of standard gauge (about 1.5 m), the 0.75 m lever of seed Table 7-2
      primary:
        preload_n: 8.99972e+4           # assumption: not in Table 6-1; Eq. 6-3 static normal force 112.364 kN minus m g / 2 = 22.367 kN
        half_spacing_m: 1.0             # assumption: axle boxes 2 m apart, usual for a locomotive bogie
        kx_npm: 3.6e+7                  # Table 6-1
        ky_npm: 4.8e+6                  # Table 6-1
        kz_npm: 2.9e+6                  # Table 6-1
        cx_nspm: 0.0                    # assumption: not given; the creep forces damp x (guidance damping given only vertically)
        cy_nspm: 0.0                    # assumption: not given; the creep forces damp y
        cz_nspm: 4.0e+4                 # Table 6-1
      sleeper:
        mass_kg: 308.0                  # assumption: not in Table 6-1; the Table 3-1 sleeper (the seed check 27.9 Hz uses 308 kg)
        ixx_kgm2: 128.0                 # assumption: seed Table 7-1 sleeper Ixx (the same 308 kg sleeper)
      ballast:
        kz_npm: 1.5e+8                  # Table 6-1
        cz_nspm: 1.9e+5                 # Table 6-1
        ky_npm: 3.0e+7                  # assumption: seed Table 7-2 lateral co-sleeper stiffness (30 MN/m)
        cy_nspm: 1.2e+5                 # assumption: seed Table 7-2 lateral co-sleeper damping (120 kN s/m)
        kroll_nmprad: 8.4375e+7         # assumption: kz * 0.75^2, the form of seed Table 7-2 (rolling = vertical * 0.75^2)
        croll_nmsprad: 1.06875e+5       # assumption: cz * 0.75^2, as seed Table 7-2
      contact:
        youngs_modulus_pa: 2.1e+11      # steel (seed Table 7-1)
        poisson_ratio: 0.3              # steel (seed Table 7-1)
        rail_crown_radius_m: 0.3        # CN60 crown radius 300 mm (docs/conventions.md section 7)
        wheel_transverse_radius_m: -1.0 # assumption: concave worn tread; gives a = 8.6 mm, b = 6.6 mm near the seed's 122 kN (Table 4-3, docs/conventions.md 7)
        conicity: 0.05                  # assumption: equivalent conicity of a worn JM3-like tread on CN60 (0.05 is the usual design value for 1:20 treads)
        friction: 0.3                   # seed Table 4-3 (mu)
      drive:
        motor_inertia_kgm2: 250.0       # assumption: traction motor rotor about 12 kg m^2 reflected through a gear ratio near 4.5 (12 * 4.5^2)
      options:
        longitudinal_dof: true
