# Wear model constants of seed chapter 4 (Table 4-1, Table 4-3), SI units.
# Read by polywear_ros.physics.wear.parameters.load_wear_parameters and by nodes as ROS parameters.
# Keys are <model>.<name>; the unit is the last part of the name where it is not [-].
# The unit slips of seed Table 4-1 (reference/model_parameters.md) are corrected here, see
# docs/decisions.md "Wear: unit slips of seed Table 4-1".
# Exponents carry a sign (1.0e+6): YAML 1.1 (PyYAML) reads 1.0e6 as a string.
/**:
  ros__parameters:
    wear:
      material:
        density_kgpm3: 7850.0       # seed Table 4-3 (rho)
        hardness_pa: 2.94e+9         # seed Table 4-3 (H = 2.94 GPa)
        friction: 0.3               # seed Table 4-3 (mu)
        longitudinal_elements: 51   # seed Table 4-3 (m); FASTSIM grid default is 50 x 50 (Fig. 4-3)
      brr:
        # Wear rate [m^2/m] times wheel diameter D, against T gamma [N] (Table 4-1, Eq. 4-3)
        k_mild_m2pn: 0.25e-12        # Table 4-1 / 4-3: 0.25 Tgamma/D * 1e-12 for Tgamma < 100 N
        t1_n: 100.0                  # Table 4-1: mild / plateau boundary
        plateau_m2: 25.0e-12         # Table 4-1: 25/D * 1e-12 for 100 <= Tgamma <= 200 N
        t2_n: 200.0                  # Table 4-1: plateau / severe boundary
        severe_slope_m2pn: 1.19e-12  # Table 4-1: (1.19 Tgamma - 154)/D * 1e-12 for Tgamma > 200 N
        severe_offset_m2: -154.0e-12 # Table 4-1 (jumps from 25e-12 to 84e-12 at 200 N, as published)
      kth:
        k_mild: 5.0e-4               # Table 4-3 (Table 4-1 range 1..10e-4)
        k_severe: 35.0e-4            # assumption: midpoint of Table 4-1's 30..40e-4; the table gives only a range
        k_catastrophic: 350.0e-4     # assumption: midpoint of Table 4-1's 300..400e-4; the table gives only a range
        sliding_low_mps: 0.2         # Table 4-1: severe band 0.2 <= s <= 0.7 m/s
        sliding_high_mps: 0.7        # Table 4-1
        pressure_ratio: 0.8          # Table 4-1: catastrophic for p_z > 0.8 H (p_z = 0.8 H counted catastrophic)
      usfd:
        # Wear rate [kg/(m m^2)] against T gamma / A [N/m^2] (Table 4-1, Eq. 4-4)
        k_mild_kgpnm: 5.3e-9         # Table 4-1 / 4-3: 5.3 Tgamma/A * 1e-9 for Tgamma/A < 10.4e+6
        i1_pa: 10.4e+6                # Table 4-1
        severe_rate: 55.0e-3         # model_parameters.md: 5.3e-9 * 10.4e+6 = 55.0e-3 (seed prints 55.0e-9, a unit slip)
        i2_pa: 77.2e+6                # Table 4-1
        catastrophic_slope_kgpnm: 61.9e-9   # published 61.9*Tgamma/A - 4778.7 ug/(m mm^2), Tgamma/A in N/mm^2
        catastrophic_offset: -4.7787        # -4778.7 ug/(m mm^2) = -4.7787 kg/(m m^2) (the seed drops it)
      zobory:
        # Wear rate [kg/(s m^2)] = K * E_dot, E_dot [W/m^2] (Table 4-1, Eq. 4-5)
        k_mild_kgpnm: 7.0e-10        # Table 4-1 / 4-3 ("around 7e-10")
        k_severe_kgpnm: 21.0e-10     # Table 4-1 ("around 21e-10")
        e_boundary_wpm2: 4.0e+6       # assumption: the seed prints 4e-6 N m/(s m^2), below any real contact (Table 4-3's mild case has E_dot = 3e+6 W/m^2); read as 4 W/mm^2 = 4e+6 W/m^2
