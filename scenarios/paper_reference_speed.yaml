# Table 2 and Figure 19 of the paper: the reference speed of Eq. (22) in the
# rotating-mass factor of Eq. (8), the overall ratio that gives the same gamma by
# Eq. (23), and what each does to the fuel consumption on WLTC class 3b.
scenario: paper-reference-speed
title: Reference speed of the rotating-mass factor (Table 2, Figure 19)
cycles: [wltc_class3b]
vehicles:
  - id: ref-1200
    name: Reference car (Table 1)
    mass_kg: 1200
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    rotating_masses: {model: speed_based, reference_speed_kmh: 20}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
studies:
  - id: reference-speed
    kind: sweep
    title: Reference speed V_ref of Eq. (22) (Table 2, Figure 19)
    field: rotating_masses.reference_speed_kmh
    values: [5.5, 10, 20, 30]
  - id: gamma-models
    kind: models
    title: Gamma by Eq. (8), by Eq. (7) and as a constant, all 1.317 at 20 km/h
    rolling_resistance: [{model: speed_linear}]
    rotating_masses:
      - {model: speed_based, reference_speed_kmh: 20}
      - {model: gear_ratio, overall_ratio: 10.536}   # Table 2: gives gamma = 1.317
      - {model: constant, gamma: 1.317}               # the same value, at every speed
