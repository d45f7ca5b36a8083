"""Catalogues, SGP4 states and Lambert arcs against independent references (python-sgp4,
ESA pykep) and the CLI."""

from __future__ import annotations

import csv
import itertools
import datetime as dt
from collections import defaultdict

import numpy as np
import pytest

import kessler_adr as k

from conftest import IRIDIUM_2021, REFERENCE


def test_catalog_loads_every_object(iridium: k.Catalog):
    assert len(iridium) == iridium.norad.shape[0] > 100
    assert iridium.norad.dtype == np.int64
    assert len(set(iridium.norad.tolist())) == len(iridium)
    assert iridium.skipped == []
    assert str(IRIDIUM_2021) in iridium.source


def test_states_match_python_sgp4(iridium: k.Catalog):
    sgp4_api = pytest.importorskip("sgp4.api")
    at = dt.datetime(2021, 10, 2, 6, 30, 0, tzinfo=dt.timezone.utc)
    ours = iridium.states(at)
    assert ours.shape == (len(iridium), 6)
    # The same instant as text gives the same states.
    np.testing.assert_array_equal(ours, iridium.states("2021-10-02T06:30:00Z"))
    lines = IRIDIUM_2021.read_text().splitlines()
    tle = {}
    for i, line in enumerate(lines):
        if line.startswith("1 ") and i + 1 < len(lines) and lines[i + 1].startswith("2 "):
            tle[int(line[2:7])] = (line, lines[i + 1])
    jd, fr = sgp4_api.jday(2021, 10, 2, 6, 30, 0.0)
    worst_km, worst_km_s = 0.0, 0.0
    for norad, row in zip(iridium.norad.tolist(), ours):
        sat = sgp4_api.Satrec.twoline2rv(*tle[norad], sgp4_api.WGS72)
        err, r, v = sat.sgp4(jd, fr)
        assert err == 0, norad
        worst_km = max(worst_km, float(np.max(np.abs(np.asarray(r) - row[:3]))))
        worst_km_s = max(worst_km_s, float(np.max(np.abs(np.asarray(v) - row[3:]))))
    # Two implementations of the same SGP4 (improved mode, WGS-72): metres at most.
    assert worst_km < 1e-3, worst_km
    assert worst_km_s < 1e-6, worst_km_s


def _pykep_cases(limit: int):
    cases = defaultdict(list)
    with open(REFERENCE / "lambert-pykep-leo.csv", newline="") as f:
        for row in csv.DictReader(f):
            cases[int(row["case_id"])].append(row)
            if len(cases) > limit:
                cases.pop(int(row["case_id"]))
                break
    return cases


def test_lambert_matches_pykep():
    """SPEC §9: every velocity component within 1e-6 km/s of pykep's, branch for branch
    (each case solved with the largest revolution count pykep found)."""
    cases = _pykep_cases(300)
    assert len(cases) == 300
    for case_id, rows in cases.items():
        r = rows[0]
        r1 = np.array([float(r[f"r1_{c}_km"]) for c in "xyz"])
        r2 = np.array([float(r[f"r2_{c}_km"]) for c in "xyz"])
        max_revs = max(int(x["revs"]) for x in rows)
        sols = k.lambert(r1, r2, float(r["tof_s"]), float(r["mu_km3_s2"]), r["prograde"] == "1", max_revs)
        assert len(sols) == len(rows), case_id
        assert [s.revs for s in sols] == sorted(int(x["revs"]) for x in rows)
        for revs in range(max_revs + 1):
            ours = [s for s in sols if s.revs == revs]
            refs = [x for x in rows if int(x["revs"]) == revs]
            ref_v = [
                np.array([float(x[f"{v}_{c}_km_s"]) for v in ("v1", "v2") for c in "xyz"]) for x in refs
            ]
            our_v = [np.concatenate([s.v1, s.v2]) for s in ours]
            # pykep lists a count's two branches in its own order: match them as a set.
            err = min(
                max(float(np.max(np.abs(a - b))) for a, b in zip(our_v, perm))
                for perm in itertools.permutations(ref_v)
            )
            assert err < 1e-6, (case_id, revs, err)
            branches = {s.branch for s in ours}
            assert branches == ({"single"} if revs == 0 else {"long-period", "short-period"})


def test_lambert_agrees_with_the_cli(cli, tmp_path):
    cases = _pykep_cases(40)
    header = "case_id,mu_km3_s2,r1_x_km,r1_y_km,r1_z_km,r2_x_km,r2_y_km,r2_z_km,tof_s,prograde,max_revs"
    lines = [header]
    for case_id, rows in cases.items():
        r = rows[0]
        cols = [r[c] for c in header.split(",")[1:-1]]
        lines.append(",".join([str(case_id), *cols, "3"]))
    (tmp_path / "in.csv").write_text("\n".join(lines) + "\n")
    cli("lambert", "--input", str(tmp_path / "in.csv"), "--output", str(tmp_path / "out.csv"), json_out=False)
    with open(tmp_path / "out.csv", newline="") as f:
        out = defaultdict(list)
        for row in csv.DictReader(f):
            if row.get("error"):
                continue
            out[int(row["case_id"])].append(row)
    compared = 0
    for case_id, rows in cases.items():
        r = rows[0]
        r1 = [float(r[f"r1_{c}_km"]) for c in "xyz"]
        r2 = [float(r[f"r2_{c}_km"]) for c in "xyz"]
        sols = k.lambert(r1, r2, float(r["tof_s"]), float(r["mu_km3_s2"]), r["prograde"] == "1", 3)
        assert [s.revs for s in sols] == [int(x["revs"]) for x in out[case_id]]
        for s, row in zip(sols, out[case_id]):
            # The CLI prints the shortest text that parses back to the same f64: bit-equal.
            assert s.v1.tolist() == [float(row[f"v1_{c}_km_s"]) for c in "xyz"]
            assert s.v2.tolist() == [float(row[f"v2_{c}_km_s"]) for c in "xyz"]
            compared += 1
    assert compared > 40


def test_lambert_rejects_bad_input():
    with pytest.raises(ValueError, match="3 components"):
        k.lambert([7000, 0], [0, 7000, 0], 3000)
    with pytest.raises(ValueError, match="max_revs"):
        k.lambert([7000, 0, 0], [0, 7000, 0], 3000, max_revs=-1)
    with pytest.raises(ValueError):
        k.lambert([7000, 0, 0], [0, 7000, 0], -5.0)
    with pytest.raises(ValueError, match="out of range"):
        k.lambert([1e300, 0, 0], [0, 7000, 0], 3000)
