# Metadata of the built-in cycle 'ftp75' (read by roadload.cycles).
name: ftp75
title: "EPA FTP-75 (UDDS + first 505 s, no soak)"
regulation: "US 40 CFR 86 Appendix I"
source: "Composed by roadload: UDDS followed by its first 505 s, without the 10-minute soak"
speed_unit: mph
compose:
  - {cycle: udds}
  - {cycle: udds, until_s: 505}
aliases: []
published_distance_km: 17.77
phases:
  - {name: bag_1, start_s: 0, end_s: 505}
  - {name: bag_2, start_s: 505, end_s: 1369}
  - {name: bag_3, start_s: 1369, end_s: 1874}
