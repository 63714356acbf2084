# Figures 15-16 of the paper: rolling resistance by Eq. (3) against Eq. (4)
# (mu_s = 1.2e-2, mu_k = 8.8e-5) for the Table 1 car on WLTC class 3b.
scenario: paper-rolling-resistance
title: Rolling resistance by Eq. (3) and by Eq. (4) (Figures 15-16)
cycles: [wltc_class3b]
vehicles:
  - id: ref-1200-eq3
    name: Reference car, f_r by Eq. (3)
    mass_kg: 1200
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    rolling_resistance: {model: speed_linear}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
  - id: ref-1200-eq4
    inherits: ref-1200-eq3
    name: Reference car, f_r by Eq. (4)
    rolling_resistance: {model: static_kinetic, mu_s: 1.2e-2, mu_k: 8.8e-5}
studies:
  - id: rolling-models
    kind: models
    title: Rolling-resistance models on WLTC class 3b
    vehicles: [ref-1200-eq3]
    rolling_resistance:
      - {model: speed_linear}
      - {model: static_kinetic}
      - {model: constant, f_r: 0.012}
