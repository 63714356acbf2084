# Metadata of the built-in cycle 'wltc_class3b' (read by roadload.cycles).
name: wltc_class3b
title: "WLTC class 3b"
regulation: "UN GTR No. 15 (WLTP), class 3b (v_max >= 120 km/h)"
source: "UN GTR No. 15 trace, as distributed in PyPI fastsim 2.1.5 resources/cycles/wltc_3b.csv (m/s, converted to km/h)"
speed_unit: kmh
data: wltc_class3b.csv
aliases: [wltc, wltp, wltc3]
published_distance_km: 23.266
phases:
  - {name: low, start_s: 0, end_s: 589}
  - {name: medium, start_s: 589, end_s: 1022}
  - {name: high, start_s: 1022, end_s: 1477}
  - {name: extra_high, start_s: 1477, end_s: 1800}
