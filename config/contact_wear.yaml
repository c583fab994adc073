# Node contact_wear: instantaneous wear depth of every ContactState sample
# (docs/architecture.md 5.1). Ranges are those of polywear_ros/io/schemas.py CONTACT_WEAR (checked
# before ROS starts). Exponents carry a sign (8.1e+10): YAML 1.1 (PyYAML) reads 8.1e10 as a string.
contact_wear:
  ros__parameters:
    # brr | kth | usfd | zobory (seed Table 4-1). BRR is global only, KTH local only (Table 4-2).
    # kth/local: the local model the seed's chapter 3 prediction uses (Table 4-3 local column).
    model: kth
    # global (H = K* T gamma, Eq. 4-1) | local (h = K# tau xi, Eq. 4-2).
    method: local
    # Local wear index, 1 or 2: 1 = |tau| |xi| (Eq. 4-36, the seed's default), 2 = tau . xi (Eq. 4-37).
    local_method: 1
    # average | maximum: seed 4.2.3 / Table 4-2 "accumulate longitudinally, then average laterally".
    handling: average
    # strip | nominal: element length 2 a(y)/nx of each strip (Eq. 4-19) or 2a/nx (Eq. 4-20).
    element_length: strip
    # FASTSIM grid, 1..1000 each: seed Figure 4-3 asks >= 50 elements per direction (Table 4-3
    # uses m = 51 longitudinal elements; 50 x 50 is the FASTSIM default of docs/conventions.md 8).
    nx: 50
    ny: 50
    # Friction coefficient mu [-], 0.01..1: seed Table 4-3.
    friction: 0.3
    # Shear modulus G [Pa], 1e9..1e12: seed Table 7-1 (rail steel, 8.1e10 Pa; wheel steel the same).
    shear_modulus_pa: 8.1e+10
    # Poisson ratio [-], 0..0.5: seed Table 7-1. Used only for blocks without kalker_c* arrays.
    poisson_ratio: 0.3
    # Wheel steel density rho [kg/m^3], 1000..20000: seed Table 4-3.
    density_kgpm3: 7850.0
    # Material hardness H [Pa], 1e8..1e11: seed Table 4-3 (2.94 GPa).
    hardness_pa: 2.94e+9
    # parabolic | elliptic FASTSIM traction bound. parabolic: Kalker's FASTSIM default (1982).
    bound: parabolic
    # Apply the mild/severe/catastrophic regimes of Table 4-1 (false: mild coefficient only).
    regimes: true
    # A parameter file with a 'wear' block of model constants, e.g. config/wear_models.yaml
    # (relative to the working directory). Empty: the library defaults, which are the values of
    # config/wear_models.yaml (Table 4-1 with its unit slips corrected).
    wear_constants_file: ""
