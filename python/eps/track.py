"""Writes the synthetic track of docs/sources.md §7.3 (`resources/tracks/synthetic_track.csv`):
curvature piecewise linear in arc length (clothoid - arc - clothoid, +curvature = left),
sampled every metre, and the speed profile v = min(25 m/s, sqrt(3 m/s^2 / |curvature|))
limited by a forward pass at +1.5 m/s^2 and a backward pass at -2.5 m/s^2.

    eps-track [--out FILE]
"""

import math
from pathlib import Path

from eps.fmu import ROOT
from eps.cli import OUTPUT, group, parser

OUT = ROOT / "resources" / "tracks" / "synthetic_track.csv"

# (length [m], curvature at the segment's end [1/m]); curvature is linear along each
# segment from the previous segment's end value
SEGMENTS = [
    (150, 0.0),
    (40, 1 / 120), (120, 1 / 120), (40, 0.0),
    (200, 0.0),
    (30, -1 / 60), (70, -1 / 60), (30, 0.0),
    (80, 0.0),
    (40, 1 / 80), (60, 1 / 80), (40, -1 / 80), (60, -1 / 80), (40, 0.0),
    (300, 0.0),
    (50, 1 / 250), (200, 1 / 250), (50, 0.0),
    (150, 0.0),
    (25, -1 / 40), (50, -1 / 40), (25, 0.0),
    (200, 0.0),
]
V_MAX, A_LAT, A_ACC, A_DEC = 25.0, 3.0, 1.5, 2.5
DS = 1.0


def curvature_profile():
    s, k = [0.0], [0.0]
    for length, end in SEGMENTS:
        start = k[-1]
        for i in range(1, round(length / DS) + 1):
            s.append(s[-1] + DS)
            k.append(start + (end - start) * i * DS / length)
    return s, k


def speed_profile(k):
    v = [min(V_MAX, math.sqrt(A_LAT / abs(c))) if c != 0 else V_MAX for c in k]
    for i in range(1, len(v)):
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2 * A_ACC * DS))
    for i in range(len(v) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * A_DEC * DS))
    return v


def main():
    ap = parser(__doc__)
    group(ap, OUTPUT).add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    s, k = curvature_profile()
    v = speed_profile(k)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as f:
        f.write("# synthetic track of docs/sources.md 7.3, written by python/eps/track.py\n")
        f.write("arcLength,curvature,speed\n")
        for row in zip(s, k, v):
            f.write(",".join(repr(x) for x in row) + "\n")
    duration = sum(DS / (0.5 * (a + b)) for a, b in zip(v, v[1:]))
    print(f"wrote {args.out}: {s[-1]:.0f} m, {duration:.1f} s, curvature {min(k):.4f} to "
          f"{max(k):.4f} 1/m, speed {3.6 * min(v):.1f} to {3.6 * max(v):.1f} km/h")


if __name__ == "__main__":
    main()
