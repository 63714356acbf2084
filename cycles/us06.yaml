# Metadata of the built-in cycle 'us06' (read by roadload.cycles).
name: us06
title: "EPA US06 Supplemental FTP"
regulation: "US 40 CFR 86 Appendix I"
source: "PyPI fastsim 2.1.5 resources/cycles/us06.csv"
speed_unit: mph
data: us06.csv
aliases: []
published_distance_km: 12.89
