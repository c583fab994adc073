# Model wheelset_cosleeper with the parameters of seed Table 3-1 (chapter 3, 4): one rigid
# wheelset of a 23 t axle-load locomotive on a co-running sleeper. Read by
# polywear_ros.physics.dynamics.load_model. SI units; the unit is the last part of each name.
# Values not in Table 3-1 are marked '# assumption: ... why plausible'.
# Exponents carry a sign (3.6e+7): YAML 1.1 (PyYAML) reads 3.6e7 as a string.
/**:
  ros__parameters:
    dynamics:
      model: wheelset_cosleeper
      gravity_mps2: 9.81
      wheelset:
        mass_kg: 3562.0                 # Table 3-1
        radius_m: 0.625                 # Table 3-1
        ixx_kgm2: 2204.4                # assumption: Table 6-1's 2822 scaled by the mass ratio 3562/4560 (same wheelset geometry)
        iyy_kgm2: 575.7                 # assumption: Table 6-1's 737 scaled by 3562/4560
        izz_kgm2: 2204.4                # assumption: as ixx (symmetric rotor, Table 6-1 has Ixx = Izz)
        contact_half_spacing_m: 0.75    # assumption: half the contact-point distance of standard gauge (about 1.5 m), the 0.75 m lever of seed Table 7-2
        # Optional wheelset imbalance U = m_u e (kg m) and its phase (rad), docs/decisions.md D60:
        # 0 here (the balanced wheelset of every seed case; the seed gives no value). A plausible
        # value: balance grade G 6.3 (ISO 1940-1 / ISO 21940-11, e_per omega_max = 6.3 mm/s; the
        # grade for a rail wheelset is an assumption) at 120 km/h (omega_max = 33.3 / 0.625 =
        # 53.3 rad/s): e_per = 6.3e-3 / 53.3 = 118 um, U = 3562 kg * 118 um = 0.42 kg m, which
        # at 70 km/h (omega = 31.1 rad/s) is a rotating force U omega^2 = 0.41 kN (order 1).
        imbalance_kg_m: 0.0
        imbalance_phase_rad: 0.0        # angle of the offset mass from the rearward horizontal towards up at phi = 0
      primary:
        preload_n: 1.05e+5              # Table 3-1 (on each primary suspension)
        half_spacing_m: 1.0             # assumption: axle boxes 2 m apart, usual for a locomotive bogie
        kx_npm: 3.6e+7                  # Table 3-1
        ky_npm: 4.8e+6                  # Table 3-1
        kz_npm: 2.9e+6                  # Table 3-1
        cx_nspm: 0.0                    # assumption: not given; the creep forces damp x (guidance damping given only vertically)
        cy_nspm: 0.0                    # assumption: not given; the creep forces damp y
        cz_nspm: 4.0e+4                 # Table 3-1
      sleeper:
        mass_kg: 308.0                  # Table 3-1
        ixx_kgm2: 128.0                 # assumption: seed Table 7-1 sleeper Ixx (the same 308 kg sleeper)
      ballast:
        kz_npm: 5.4e+8                  # Table 3-1 (total under the sleeper, Eq. 3-4)
        cz_nspm: 1.5e+5                 # Table 3-1
        ky_npm: 3.0e+7                  # assumption: seed Table 7-2 lateral co-sleeper stiffness (30 MN/m)
        cy_nspm: 1.2e+5                 # assumption: seed Table 7-2 lateral co-sleeper damping (120 kN s/m)
        kroll_nmprad: 3.0375e+8         # assumption: kz * 0.75^2, the form of seed Table 7-2 (rolling = vertical * 0.75^2)
        croll_nmsprad: 8.4375e+4        # assumption: cz * 0.75^2, as seed Table 7-2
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
