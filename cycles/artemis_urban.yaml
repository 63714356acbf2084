# Metadata of the built-in cycle 'artemis_urban' (read by roadload.cycles).
name: artemis_urban
title: "ARTEMIS (CADC) urban"
regulation: "Andre (2004), Sci. Total Environ. 334-335, 73-84"
source: "PyPI carculator_utils 1.3.5 data/driving_cycles/car.csv, column 'CADC Urban'"
speed_unit: kmh
data: artemis_urban.csv
aliases: [cadc_urban]
published_distance_km: 4.87
