# Metadata of the built-in cycle 'hwfet' (read by roadload.cycles).
name: hwfet
title: "EPA Highway Fuel Economy Test (HWFET)"
regulation: "US 40 CFR 600 Appendix I"
source: "PyPI fastsim 2.1.5 resources/cycles/hwfet.csv"
speed_unit: mph
data: hwfet.csv
aliases: []
published_distance_km: 16.51
