# Metadata of the built-in cycle 'nedc' (read by roadload.cycles).
name: nedc
title: "NEDC (ECE-15 x 4 + EUDC)"
regulation: "UNECE Regulation 83 / Directive 70/220/EEC Annex III as amended by 98/69/EC"
source: "Breakpoints written from the regulation's table of operations; linear between breakpoints, resampled to 1 Hz by roadload"
speed_unit: kmh
breakpoints: nedc_breakpoints.csv
aliases: []
published_distance_km: 11.007
phases:
  - {name: udc, start_s: 0, end_s: 780}
  - {name: eudc, start_s: 780, end_s: 1180}
