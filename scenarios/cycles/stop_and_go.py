"""Write stop_and_go.csv: a delivery round of short hops with standstills (about 10 min).

Deterministic (no random numbers): each hop starts from rest, accelerates at
1.0 m/s2 to its speed, cruises, brakes at 1.25 m/s2 to rest and stands still
(a delivery). 1 Hz samples, time_s,speed_kmh. Run from this folder:
``python stop_and_go.py``.
"""

from pathlib import Path

ACCEL_KMH_S = 3.6  # 1.0 m/s2
DECEL_KMH_S = 4.5  # 1.25 m/s2
START_S = 10  # standing at the depot before the first hop
HOPS = (  # (speed [km/h], cruise [s], standstill after it [s])
    (30, 8, 20), (40, 15, 25), (25, 5, 30), (45, 20, 18), (35, 10, 40), (20, 4, 22),
    (50, 25, 20), (30, 6, 35), (40, 12, 15), (25, 8, 28), (45, 18, 25), (30, 10, 30),
)  # fmt: skip


def speeds() -> list[float]:
    out = [0.0] * START_S
    for top, cruise, stop in HOPS:
        v = 0.0
        while v < top:  # accelerate
            v = min(top, v + ACCEL_KMH_S)
            out.append(v)
        out += [float(top)] * cruise
        while v > 0:  # brake to rest
            v = max(0.0, v - DECEL_KMH_S)
            out.append(v)
        out += [0.0] * stop
    return out


def main() -> None:
    lines = ["time_s,speed_kmh"] + [f"{t},{v:.2f}" for t, v in enumerate(speeds())]
    Path(__file__).with_name("stop_and_go.csv").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
