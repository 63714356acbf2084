# Metadata of the built-in cycle 'artemis_rural' (read by roadload.cycles).
name: artemis_rural
title: "ARTEMIS (CADC) rural road"
regulation: "Andre (2004), Sci. Total Environ. 334-335, 73-84"
source: "PyPI carculator_utils 1.3.5 data/driving_cycles/car.csv, column 'CADC Road'"
speed_unit: kmh
data: artemis_rural.csv
aliases: []
published_distance_km: 17.27
