# The reference vehicle of the paper's Table 1 on WLTC class 3b and the
# Appendix A cycles. The references are the forward-facing MATLAB/Simulink
# figures the paper quotes in Section 5.
scenario: paper-table1
title: Table 1 vehicle over WLTC class 3b and the Appendix A cycles
cycles: [wltc_class3b, nedc, us06, udds, artemis_urban]
constants: {g_m_s2: 9.81, air_density_kg_m3: 1.225}
vehicles:
  - id: ref-1200
    name: Reference car (Table 1)
    mass_kg: 1200
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    rolling_resistance: {model: speed_linear}                        # Eq. (3)
    rotating_masses: {model: speed_based, reference_speed_kmh: 20}   # Eq. (8) + (22)
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
references:
  # fuel_l_100km / hybrid_fuel_l_100km: the paper's forward-facing model, which Eq. (18)
  # compares with; published_*: what the paper printed for this same backward-facing
  # method, and the Eq. (18) differences it printed, shown beside this tool's values.
  - vehicle: ref-1200
    cycle: wltc_class3b
    fuel_l_100km: 6.13
    hybrid_fuel_l_100km: 5.55
    source: "forward-facing MATLAB/Simulink model (paper, Section 5)"
    published_fuel_l_100km: 6.18
    published_hybrid_fuel_l_100km: 5.25
    published_diff_pct: -0.69
    published_hybrid_diff_pct: 5.45
    published_source: "the paper's backward-facing estimate (Section 5)"
