# Section 6 of the paper: the largest mass a mild hybrid may have and still
# consume what the conventional 1200 kg car of Table 1 consumes on WLTC class 3b.
# The paper iterated in 50 kg steps from 1200 to 1800 kg and found 1650 kg.
scenario: paper-mass-study
title: Largest hybrid mass at the conventional car's consumption (Section 6)
cycles: [wltc_class3b]
vehicles:
  - id: ref-1200
    name: Reference car (Table 1), conventional and mild hybrid
    mass_kg: 1200
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    rolling_resistance: {model: speed_linear}
    rotating_masses: {model: speed_based, reference_speed_kmh: 20}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
studies:
  - id: mass-sweep
    kind: sweep
    title: Fuel consumption against mass, 1200-1800 kg (Figure 20)
    field: mass_kg
    values: {from: 1200, to: 1800, step: 50}
  - id: hybrid-mass
    kind: solve
    title: Hybrid mass with the conventional 1200 kg car's consumption (Figure 21)
    vehicle: ref-1200
    field: mass_kg
    cycle: wltc_class3b
    figure: hybrid_fuel_l_100km
    target: {vehicle: ref-1200, figure: fuel_l_100km}
    bounds: [1200, 1800]
    step: 50
    published_value: 1650
    published_source: "paper, Section 6: 50 kg iteration from 1200 to 1800 kg"
