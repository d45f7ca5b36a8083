"""Independent reference for kessler's J2 propagator (issue 26): GTOC9 debris states turned
from their elements into Cartesian states here (Kepler's equation by Newton), then flown under
Kepler + J2 by SciPy's DOP853 at rtol 1e-13, atol 1e-13 km. Writes
testdata/gtoc9/j2-reference.csv, read by crates/kessler-orbits/tests/j2_reference.rs.

    python3 scripts/j2_reference.py   # needs numpy and scipy
"""
import csv
import math
import pathlib

import numpy as np
from scipy.integrate import solve_ivp

MU = 398600.4418  # km^3/s^2
J2 = 1.08262668e-3
RE = 6378.137  # km
ROOT = pathlib.Path(__file__).resolve().parent.parent


def accel(t, y):
    x, yy, z = y[:3]
    r2 = x * x + yy * yy + z * z
    r = math.sqrt(r2)
    k = 1.5 * J2 * (RE / r) ** 2
    z2 = z * z / r2
    f = -MU / (r2 * r)
    return [y[3], y[4], y[5],
            f * x * (1 + k * (1 - 5 * z2)),
            f * yy * (1 + k * (1 - 5 * z2)),
            f * z * (1 + k * (3 - 5 * z2))]


def state(a, e, i, raan, argp, m):
    ecc = m
    for _ in range(50):
        ecc -= (ecc - e * math.sin(ecc) - m) / (1 - e * math.cos(ecc))
    nu = 2 * math.atan2(math.sqrt(1 + e) * math.sin(ecc / 2), math.sqrt(1 - e) * math.cos(ecc / 2))
    p = a * (1 - e * e)
    r = p / (1 + e * math.cos(nu))
    rp = np.array([r * math.cos(nu), r * math.sin(nu), 0.0])
    vp = math.sqrt(MU / p) * np.array([-math.sin(nu), e + math.cos(nu), 0.0])
    co, so, ci, si, cw, sw = (math.cos(raan), math.sin(raan), math.cos(i), math.sin(i),
                              math.cos(argp), math.sin(argp))
    rot = np.array([
        [co * cw - so * sw * ci, -co * sw - so * cw * ci, so * si],
        [so * cw + co * sw * ci, -so * sw + co * cw * ci, -co * si],
        [sw * si, cw * si, ci]])
    return rot @ rp, rot @ vp


def main():
    rows = [l.split() for l in (ROOT / "testdata/gtoc9/debris_data.txt").read_text().splitlines() if l.strip()]
    out = []
    for k in (0, 19, 47, 101):
        f = [float(x) for x in rows[k]]
        r, v = state(f[2] / 1000, f[3], f[4], f[5], f[6], f[7])
        for days in (0.5, 2.0, 10.0):
            sol = solve_ivp(accel, (0, days * 86400), np.concatenate([r, v]), method="DOP853",
                            rtol=1e-13, atol=1e-13)
            y = sol.y[:, -1]
            out.append([int(f[0]), days, *r, *v, *y])
    with open(ROOT / "testdata/gtoc9/j2-reference.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["id", "days", "x0_km", "y0_km", "z0_km", "vx0_km_s", "vy0_km_s", "vz0_km_s",
                    "x_km", "y_km", "z_km", "vx_km_s", "vy_km_s", "vz_km_s"])
        for row in out:
            w.writerow([row[0], row[1]] + [repr(float(x)) for x in row[2:]])


if __name__ == "__main__":
    main()
