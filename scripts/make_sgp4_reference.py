#!/usr/bin/env python3
"""Reference TEME states from python-sgp4 (Vallado's C++ SGP4, WGS-72, improved mode) for the
kessler-orbits test `sgp4_reference`. Reads TLEs from testdata/data (byte-for-byte copies of the
public files listed in testdata/data/SOURCES.md); writes only NORAD ids, instants and states.

    pip install sgp4==2.27
    python3 scripts/make_sgp4_reference.py > crates/kessler-orbits/tests/data/sgp4-python-reference.csv
"""
import os
import random
import sys
from datetime import datetime, timedelta, timezone

import sgp4
from sgp4.api import Satrec, WGS72, jday

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "testdata", "data")
FILES = [
    "iridium-33-debris-2021-10-02.tle",
    "iridium-33-debris-2017-03-06.tle",
    "iridium-33-debris-2025-02-15.tle",
    "cosmos-2251-debris-2021-10-02.tle",
    "leo-debris-mixed-cosmos2251-iridium33-fengyun-2022-03-09.tle",
    "full-catalog-all-2020-05-24.tle",
]
# Offsets from each file's median epoch: before, at, and days after (the mission window).
OFFSETS_H = [-48.0, 0.0, 7.3, 30.0, 96.0, 240.0]


def records(path):
    lines = [l.rstrip() for l in open(path, encoding="ascii") if l.strip()]
    i = 0
    while i < len(lines):
        if lines[i].startswith("1 ") and i + 1 < len(lines) and lines[i + 1].startswith("2 "):
            yield lines[i], lines[i + 1]
            i += 2
        else:
            i += 1


def main():
    rng = random.Random(20261214)
    w = sys.stdout
    w.write(f"# python-sgp4 {sgp4.__version__}, WGS72, opsmode 'i'\n")
    w.write("file,norad,utc,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s\n")
    for name in FILES:
        recs = list(records(os.path.join(DATA, name)))
        sats = [Satrec.twoline2rv(l1, l2, WGS72) for l1, l2 in recs]
        epochs = sorted(s.jdsatepoch + s.jdsatepochF for s in sats)
        median_jd = epochs[(len(epochs) - 1) // 2]
        base = datetime(1858, 11, 17, tzinfo=timezone.utc) + timedelta(days=median_jd - 2400000.5)
        base = base.replace(microsecond=0)
        picks = rng.sample(range(len(sats)), min(12, len(sats)))
        for k in picks:
            sat = sats[k]
            for off in OFFSETS_H:
                t = base + timedelta(hours=off, seconds=rng.randint(0, 3599))
                jd, fr = jday(t.year, t.month, t.day, t.hour, t.minute, t.second)
                err, r, v = sat.sgp4(jd, fr)
                if err != 0:
                    continue
                w.write(
                    f"{name},{sat.satnum},{t.strftime('%Y-%m-%dT%H:%M:%SZ')},"
                    + ",".join(f"{x:.9f}" for x in (*r, *v))
                    + "\n"
                )


if __name__ == "__main__":
    main()
