# Model wheelset_flexible: the Table 6-1 wheelset of config/wheelset_table6_1.yaml (the same
# rigid parameters, copied) with the flexible modes of seed Table 6-2 as modal coordinates
# (polywear_ros.physics.dynamics.models.flexible_wheelset). SI units; the unit is the last part of each name.
# Values not in Tables 6-1/6-2 are marked '# assumption: ... why plausible'.
# Exponents carry a sign (3.6e+7): YAML 1.1 (PyYAML) reads 3.6e7 as a string.
#
# Mode shapes: (u_x, u_y, u_z, r_y, r_z) at each wheel's contact point per unit modal coordinate:
# longitudinal, lateral, vertical displacement of the wheel's material point at the contact (m per
# unit q), rotation about the axle (rad per unit q; spin direction), rotation about the vertical
# (rad per unit q; turns the rolling direction). Left wheel y = +0.75 m, right y = -0.75 m.
# Assumed masses behind the shapes (not in the seed): each wheel 1100 kg with polar inertia
# 300 kg m^2 and diametral 150 kg m^2 (2 x 300 of the Table 6-1 Iyy 737 kg m^2), the axle with
# the distributed attachments (seed 6.2) 2360 kg over 2.2 m.
/**:
  ros__parameters:
    dynamics:
      model: wheelset_flexible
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
      flexible:
        modes:
          torsional:                    # seed Table 6-2 mode 1 (substructure 50.05 Hz)
            frequency_hz: 50.05
            damping_ratio: 0.01         # assumption: 1 % structural damping of a steel shaft (seed gives none)
            modal_mass: 620.0           # assumption (kg m^2, q = twist of the left wheel): 2 x 300 kg m^2 wheels + axle share, wheels counter-rotating about a mid-axle node
            shape_left: [0.0, 0.0, 0.0, 1.0, 0.0]
            shape_right: [0.0, 0.0, 0.0, -1.0, 0.0]
          bending_1_vertical:           # seed Table 6-2 mode 2 (71.30 Hz), vertical-plane shape
            frequency_hz: 71.30
            damping_ratio: 0.01         # assumption: 1 %
            modal_mass: 450.0           # assumption (kg m^2, q = tilt of the left wheel about x): wheel diametral inertia 2 x 150, wheel translation, axle bending (parabolic shape orthogonal to the rigid bounce) 143
            shape_left: [0.0, 0.625, 0.055, 0.0, 0.0]    # wheels tilt outward: the contact point moves r0 per rad laterally; wheel centre 0.055 m per rad (parabolic axle shape with the node near the wheels)
            shape_right: [0.0, -0.625, 0.055, 0.0, 0.0]
          bending_1_horizontal:         # the orthogonal twin of mode 2 (seed 6.2: two identical shapes of a symmetric body)
            frequency_hz: 71.30
            damping_ratio: 0.01         # assumption: 1 %
            modal_mass: 450.0           # assumption: as the vertical twin
            shape_left: [0.055, 0.0, 0.0, 0.0, -1.0]     # wheel centres move forward, the wheels turn (toe) about z
            shape_right: [0.055, 0.0, 0.0, 0.0, 1.0]
          bending_2_vertical:           # seed Table 6-2 mode 3 (136.00 Hz), antisymmetric
            frequency_hz: 136.00
            damping_ratio: 0.01         # assumption: 1 %
            modal_mass: 420.0           # assumption (kg m^2, q = tilt of both wheels about x): 2 x 150 + wheel translation + axle 100
            shape_left: [0.0, 0.625, 0.08, 0.0, 0.0]     # both wheels tilt the same way: both contact points move laterally together (sensitive to lateral excitation, seed 6.6 (2))
            shape_right: [0.0, 0.625, -0.08, 0.0, 0.0]
          bending_2_horizontal:         # the orthogonal twin of mode 3
            frequency_hz: 136.00
            damping_ratio: 0.01         # assumption: 1 %
            modal_mass: 420.0           # assumption: as the vertical twin
            shape_left: [0.08, 0.0, 0.0, 0.0, -1.0]
            shape_right: [-0.08, 0.0, 0.0, 0.0, -1.0]
          umbrella:                     # seed Table 6-2 mode 4 (288.07 Hz)
            frequency_hz: 288.07
            damping_ratio: 0.01         # assumption: 1 %
            modal_mass: 800.0           # assumption (kg, q = outward axial rim displacement at the left contact): about 36 % of the two wheels' mass moves with the rims
            shape_left: [0.0, 1.0, 0.0, 0.0, 0.0]
            shape_right: [0.0, -1.0, 0.0, 0.0, 0.0]
