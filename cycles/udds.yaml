# Metadata of the built-in cycle 'udds' (read by roadload.cycles).
name: udds
title: "EPA UDDS (FTP-72, LA4)"
regulation: "US 40 CFR 86 Appendix I"
source: "PyPI fastsim 2.1.5 resources/cycles/udds.csv"
speed_unit: mph
data: udds.csv
aliases: [ftp72, la4]
published_distance_km: 11.99
phases:
  - {name: bag_1, start_s: 0, end_s: 505}
  - {name: bag_2, start_s: 505, end_s: 1369}
