# A delivery van with what the paper leaves out on purpose (issue 12): idling at
# standstill, a constant auxiliary load, the payload, and a 48 V mild hybrid with
# limits: its machine recovers at most 12 kW, into a 0.5 kWh battery that assists
# traction with at most 10 kW. On FTP-75, HWFET (the US city and highway cycles) and
# a stop-and-go delivery round of short hops (cycles/stop_and_go.csv, written by
# cycles/stop_and_go.py). The variants show what stop-start and the battery change;
# the report gives the charge-sustaining consumption (never credited for energy
# borrowed from the battery), the battery's balance and how long each limit was active.
scenario: delivery-van
title: Delivery van with a 48 V mild hybrid on FTP-75, HWFET and a stop-and-go round
cycles:
  - ftp75
  - hwfet
  - file: cycles/stop_and_go.csv
    name: stop_and_go
    title: Stop-and-go delivery round (12 short hops with standstills)
vehicles:
  - id: van
    name: Van, 48 V hybrid
    mass_kg: 2500                      # kerb mass and driver, with the payload below
    payload_kg: 800                    # within mass_kg: energy per payload tonne-km
    drag_coefficient: 0.35
    frontal_area_m2: 3.8
    engine_efficiency: 0.28            # a diesel's average over a cycle
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65          # eta_ME: wheels to battery and back
    fuel: diesel
    idle_fuel_l_h: 0.8                 # the engine idles at every stop...
    stop_start: false                  # ...unless stop-start turns it off (a variant below)
    auxiliary_power_kw: 1.5            # lights, fans, the cargo area's equipment
    recovery_power_kw: 12              # a 48 V belt starter-generator
    battery: {usable_energy_kwh: 0.5, start_soc: 0.5, assist_power_kw: 10}
  - id: van-stop-start
    inherits: van
    name: Van, stop-start
    stop_start: true                   # no idle fuel at standstill
  - id: van-no-battery
    inherits: van
    name: Van, no battery
    battery: null                      # the 12 kW cap only: Eq. (20) credits it at once
baseline: van
