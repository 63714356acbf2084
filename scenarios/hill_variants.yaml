# A family of variants over a hilly commute (a user CSV cycle with a grade
# column and non-uniform time steps) and WLTC class 3b. The variants inherit
# from the base car and change one thing each.
scenario: hill-variants
title: Base car and three variants on a hilly commute and WLTC class 3b
cycles:
  - wltc
  - file: cycles/hill_commute.csv
    name: hill_commute
    title: Hilly commute (4 % up, 2 % down)
    phases:
      - {name: town_out, start_s: 0, end_s: 95}
      - {name: climb, start_s: 95, end_s: 155}
      - {name: descent, start_s: 155, end_s: 215}
      - {name: town_in, start_s: 215, end_s: 320}
vehicles:
  - id: base
    name: Base car
    mass_kg: 1350
    drag_coefficient: 0.31
    frontal_area_m2: 2.2
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
  - id: base-heavy
    inherits: base
    name: Base car, +250 kg payload
    mass_kg: 1600
  - id: base-low-drag
    inherits: base
    name: Base car, low-drag body
    drag_coefficient: 0.26
  - id: base-eq4
    inherits: base
    name: Base car, rolling resistance by Eq. (4)
    rolling_resistance: {model: static_kinetic, mu_s: 0.012, mu_k: 8.8e-5}
