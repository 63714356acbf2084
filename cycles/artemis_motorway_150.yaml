# Metadata of the built-in cycle 'artemis_motorway_150' (read by roadload.cycles).
name: artemis_motorway_150
title: "ARTEMIS (CADC) motorway, 150 km/h variant"
regulation: "Andre (2004), Sci. Total Environ. 334-335, 73-84"
source: "PyPI carculator_utils 1.3.5 data/driving_cycles/car.csv, column 'CADC Motorway'"
speed_unit: kmh
data: artemis_motorway_150.csv
aliases: []
published_distance_km: 29.55
