"""`kessler export` and `kessler view`, checked from outside kessler.

- The OEM file is read by an independent reader (the `oem` package), interpolated at random
  epochs, and compared with the chaser's states from `kessler_adr.chaser_states`.
- The CZML's Earth-fixed positions are compared with astropy's TEME → ITRS conversion.
- The viewer page is opened in headless Chromium (Debian's `chromium` and `chromium-driver`,
  driven by Selenium): no console errors, a drawn canvas, and the chaser where the plan puts it
  when the slider moves. `.ci/run` sets KESSLER_REQUIRE_BROWSER=1, so there a missing browser
  fails instead of skipping.
"""

from __future__ import annotations

import csv
import json
import math
import os
import random
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

import kessler_adr as k

from conftest import IRIDIUM_2021, kessler_binary


@pytest.fixture(scope="module")
def run_cli():
    binary = kessler_binary()
    if binary is None:
        pytest.skip("no kessler binary (build it with cargo, or set KESSLER_BIN)")

    def run(*args: str, ok: bool = True) -> subprocess.CompletedProcess:
        done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        if ok and done.returncode != 0:
            raise AssertionError(f"kessler {' '.join(map(str, args))} failed: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="module")
def campaign(tmp_path_factory, run_cli):
    """A 20-candidate campaign on real Iridium 33 debris (phasing: waits, multi-revolution
    arcs, a depot), planned by greedy and beam; its plan file and scenario."""
    d = tmp_path_factory.mktemp("campaign")
    run_cli(
        "scenario", "sample", "--catalog", IRIDIUM_2021, "--count", 1, "--objects", 20,
        "--model", "phasing", "--mission", "max-visits", "--dv-budget-km-s", 3,
        "--horizon-days", 5, "--service-s", 1800, "--out", d / "scenarios",
    )
    scenario = d / "scenarios" / "scenario-000.json"
    plan = run_cli("plan", "--scenario", scenario, "--planner", "greedy,beam", "--json").stdout
    (d / "plan.json").write_text(plan)
    plans = json.loads(plan)["plans"]
    assert [p["planner"] for p in plans] == ["greedy", "beam"]
    assert all(p["visits"] >= 3 for p in plans)
    return d, scenario, plans


def segments(path: Path) -> list[dict]:
    """The CSV export's rows grouped by segment."""
    out: dict[int, dict] = {}
    with path.open() as f:
        for row in csv.DictReader(f):
            seg = out.setdefault(int(row["segment"]), {"kind": row["kind"], "t": []})
            seg["t"].append(float(row["t_s"]))
    return [out[key] for key in sorted(out)]


def test_oem_read_by_an_independent_reader_matches_kesslers_states(campaign, run_cli):
    from astropy.time import Time, TimeDelta
    from oem import OrbitEphemerisMessage

    d, scenario_path, plans = campaign
    out = d / "beam.oem"
    run_cli("export", d / "plan.json", "--format", "oem", "--step-s", 60, "--planner", "beam", "--out", out)
    ephemeris = OrbitEphemerisMessage.open(out)
    segs = list(ephemeris)
    # One segment per leg and per stay (the parking orbit first when the first burn waits).
    legs = len(plans[1]["legs"])
    assert legs <= len(segs) <= 2 * legs + 1
    for s in segs:
        assert s.metadata["REF_FRAME"] == "TEME"
        assert s.metadata["TIME_SYSTEM"] == "UTC"
        assert s.metadata["CENTER_NAME"] == "EARTH"
    scenario = k.Scenario.load(scenario_path)
    t0 = Time(json.loads(scenario_path.read_text())["t0"].rstrip("Z"), scale="utc")
    rng = random.Random(7)
    epochs, times = [], []
    for _ in range(60):
        s = rng.choice(segs)
        span = (s.useable_stop_time - s.useable_start_time).sec
        epoch = s.useable_start_time + TimeDelta(rng.uniform(0.02, 0.98) * span, format="sec")
        epochs.append(epoch)
        times.append((epoch - t0).sec)
    ours = k.chaser_states(scenario, plans[1]["sequence"], times)
    worst_r = worst_v = 0.0
    for epoch, mine in zip(epochs, ours):
        state = ephemeris(epoch)
        worst_r = max(worst_r, float(np.linalg.norm(np.asarray(state.position) - mine[:3])))
        worst_v = max(worst_v, float(np.linalg.norm(np.asarray(state.velocity) - mine[3:])))
    # Lagrange of degree 7 over 60-s samples printed to the millimetre: within a metre and
    # a millimetre per second of kessler's own states.
    assert worst_r < 1e-3, f"position off by {worst_r * 1000:.3f} m"
    assert worst_v < 1e-6, f"velocity off by {worst_v * 1e6:.3f} mm/s"


def test_csv_rows_are_kesslers_states(campaign, run_cli):
    d, scenario_path, plans = campaign
    out = d / "greedy.csv"
    run_cli("export", d / "plan.json", "--format", "csv", "--step-s", 120, "--out", out)
    with out.open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == [
        "t_s", "utc", "segment", "kind", "leg", "from", "to",
        "x_km", "y_km", "z_km", "vx_km_s", "vy_km_s", "vz_km_s", "spacecraft",
    ]
    assert {r["spacecraft"] for r in rows} == {"1"}
    inside = [r for r in rows if r["kind"] != "leg" or float(r["t_s"]) < float(rows[-1]["t_s"])]
    sample = inside[:: max(1, len(inside) // 50)]
    ours = k.chaser_states(k.Scenario.load(scenario_path), plans[0]["sequence"], [float(r["t_s"]) for r in sample])
    for r, mine in zip(sample, ours):
        pos = np.array([float(r[c]) for c in ("x_km", "y_km", "z_km")])
        # A row at a burn holds the segment's own side of it; positions agree either way.
        assert np.linalg.norm(pos - mine[:3]) < 1e-3, r
    steps = np.diff([float(r["t_s"]) for r in rows])
    assert steps.max() <= 120 + 1e-6 and steps.min() >= 0


def test_czml_is_earth_fixed_as_astropy_converts_teme(campaign, run_cli):
    from astropy import units as u
    from astropy.coordinates import ITRS, TEME, CartesianRepresentation
    from astropy.time import Time
    from astropy.utils import iers

    iers.conf.auto_download = False  # no network: the IERS-B table astropy ships covers 2021
    d, scenario_path, plans = campaign
    out = d / "greedy.czml"
    run_cli("export", d / "plan.json", "--format", "czml", "--out", out)
    packets = json.loads(out.read_text())
    assert packets[0]["id"] == "document" and packets[0]["version"] == "1.0"
    chaser = next(p for p in packets if p["id"] == "chaser")
    intervals = chaser["position"]
    assert all(i["referenceFrame"] == "FIXED" for i in intervals)
    visited = {f"NORAD-{n}" for n in plans[0]["sequence"] if n != "depot"}
    assert visited <= {p["id"] for p in packets}
    scenario = k.Scenario.load(scenario_path)
    checked = 0
    t0 = Time(json.loads(scenario_path.read_text())["t0"].rstrip("Z"), scale="utc")
    for interval in intervals[:: max(1, len(intervals) // 6)]:
        start = Time(interval["epoch"].rstrip("Z"), scale="utc")
        cart = interval["cartesian"]
        for j in range(0, len(cart), 4 * max(1, len(cart) // 20)):
            dt, x, y, z = cart[j : j + 4]
            epoch = start + dt * u.s
            t_s = (epoch - t0).sec
            teme = k.chaser_states(scenario, plans[0]["sequence"], [t_s])[0][:3]
            itrs = TEME(CartesianRepresentation(teme * u.km), obstime=epoch).transform_to(ITRS(obstime=epoch))
            want = itrs.cartesian.xyz.to_value(u.m)
            # kessler rotates by GMST with UT1 = UTC and no polar motion: < 0.5 km in LEO.
            assert math.dist([x, y, z], want) < 500.0, (interval["interval"], dt)
            checked += 1
    assert checked >= 6


def test_export_refuses_what_it_cannot_write(campaign, run_cli, tmp_path):
    d, scenario_path, _ = campaign
    bad = run_cli("export", d / "plan.json", "--format", "oem", "--step-s", 0, "--out", tmp_path / "x.oem", ok=False)
    assert bad.returncode != 0 and "--step-s" in bad.stderr
    bad = run_cli("export", d / "plan.json", "--format", "oem", "--planner", "ga", "--out", tmp_path / "x.oem", ok=False)
    assert bad.returncode != 0 and "greedy, beam" in bad.stderr
    (tmp_path / "x.oem").write_text("keep me")
    bad = run_cli("export", d / "plan.json", "--format", "oem", "--out", tmp_path / "x.oem", ok=False)
    assert bad.returncode != 0 and (tmp_path / "x.oem").read_text() == "keep me"


# ------------------------------------------------------------------------------ the browser


def browser():
    """A headless Chromium driven by Selenium, or a skip (a failure under .ci/run)."""
    required = os.environ.get("KESSLER_REQUIRE_BROWSER") == "1"
    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    driver = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        if required:
            pytest.fail("selenium is not installed")
        pytest.skip("selenium is not installed")
    if not (Path(chromium).is_file() and Path(driver).is_file()):
        if required:
            pytest.fail("chromium and chromium-driver are not installed")
        pytest.skip("chromium and chromium-driver are not installed (apt install chromium chromium-driver)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in (
        "--headless=new", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run", "--window-size=1280,860",
    ):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=opts)


def open_page(driver, page: Path):
    driver.get(page.resolve().as_uri())
    for _ in range(100):
        if driver.execute_script("return !!(window.kesslerView && window.kesslerView.ready)"):
            return
        time.sleep(0.05)
    raise AssertionError(f"{page} never became ready: {driver.get_log('browser')}")


def severe(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def move_slider(driver, t_s: float) -> dict:
    """Moves the page's time slider as a user's drag does (its value, then an `input` event)."""
    return driver.execute_script(
        "const s = document.getElementById('time'); s.value = String(arguments[0]);"
        "s.dispatchEvent(new Event('input', {bubbles: true})); return window.kesslerView.chaser();",
        t_s,
    )


def test_the_view_in_a_real_browser(campaign, run_cli, tmp_path):
    d, scenario_path, plans = campaign
    page = tmp_path / "view.html"
    done = run_cli("view", d / "plan.json", "--out", page)
    assert "2 plans" in done.stderr
    # The other spelling plans the scenario itself.
    run_cli("view", "--scenario", scenario_path, "--planner", "greedy", "--out", tmp_path / "now.html")
    assert page.stat().st_size < 3_000_000
    scenario = k.Scenario.load(scenario_path)
    driver = browser()
    try:
        open_page(driver, page)
        assert severe(driver) == []
        stats = driver.execute_script("return window.kesslerView.canvasStats()")
        assert stats["webgl"] and stats["width"] > 300 and stats["height"] > 200
        assert stats["lit"] > 0.03, f"the 3D canvas is blank: {stats}"
        assert driver.execute_script("return window.kesslerView.planners") == ["greedy", "beam"]
        # The middle of every leg and every stay of both plans: the chaser is where the plan
        # puts it, and drawn there.
        for index, plan in enumerate(plans):
            driver.execute_script(
                "const s = document.getElementById('plan'); s.value = String(arguments[0]);"
                "s.dispatchEvent(new Event('change'));",
                index,
            )
            assert driver.execute_script("return window.kesslerView.plan()") == index
            times, kinds = [], []
            previous = 0.0
            for leg in plan["legs"]:
                if leg["depart_s"] - previous > 1:
                    times.append(0.5 * (previous + leg["depart_s"]))
                    kinds.append("coast" if previous > 0 else "parking")
                times.append(0.5 * (leg["depart_s"] + leg["arrive_s"]))
                kinds.append("leg")
                previous = leg["arrive_s"]
            ours = k.chaser_states(scenario, plan["sequence"], times)
            for t, kind, mine in zip(times, kinds, ours):
                shown = move_slider(driver, t)
                assert shown["kind"] == kind, (t, shown)
                err = math.dist(shown["position_km"], mine[:3])
                # On a leg the page flies the same arc (metres); elsewhere it steps a body from
                # its nearest sample (docs/viewer.md: within 15 km, under a pixel here).
                assert err < (0.05 if kind == "leg" else 15.0), (plan["planner"], kind, t, err)
                x, y = driver.execute_script("return window.kesslerView.screenOf(arguments[0])", list(mine[:3]))
                near = driver.execute_script(
                    "const out = []; for (let dx = -3; dx <= 3; dx++) for (let dy = -3; dy <= 3; dy++)"
                    " out.push(window.kesslerView.pixelAt(arguments[0] + dx, arguments[1] + dy)); return out;",
                    x, y,
                )
                assert any(r > 200 and g < 110 and b < 110 for r, g, b in near), (t, x, y, near[:3])
        # Play moves time on, pause stops it.
        move_slider(driver, 0)
        driver.find_element("id", "play").click()
        time.sleep(0.6)
        driver.find_element("id", "play").click()
        t_played = driver.execute_script("return window.kesslerView.time()")
        assert t_played > 0
        time.sleep(0.3)
        assert driver.execute_script("return window.kesslerView.time()") == t_played
        # Hovering an object shows its NORAD id.
        from selenium.webdriver import ActionChains

        canvas = driver.find_element("id", "gl")
        objects = driver.execute_script("return window.kesslerView.objects()")
        box = driver.execute_script("const b = arguments[0].getBoundingClientRect(); return [b.width, b.height];", canvas)
        shown = None
        for o in objects:
            x, y = driver.execute_script("return window.kesslerView.screenOf(arguments[0])", o["position_km"])
            if 10 < x < box[0] - 10 and 10 < y < box[1] - 10:
                ActionChains(driver).move_to_element_with_offset(canvas, int(x - box[0] / 2), int(y - box[1] / 2)).perform()
                shown = driver.execute_script("return window.kesslerView.tooltip()")
                if shown:
                    break
        assert shown is not None and "NORAD" in shown, shown
        assert severe(driver) == []
        shot = os.environ.get("KESSLER_VIEW_SCREENSHOT")
        if shot:
            move_slider(driver, 0.4 * plans[0]["end_s"])
            driver.save_screenshot(shot)
    finally:
        driver.quit()


# ------------------------------------------------------------------------------ a fleet

BEST = Path(__file__).resolve().parents[2] / "docs" / "gtoc9" / "best"


def mission_events(path: Path) -> list[list[float]]:
    """A GTOC9 mission file's event lines: epoch [MJD2000], x y z [m], vx vy vz [m/s], Δv, id."""
    return [list(map(float, line.split())) for line in path.read_text().splitlines() if line and not line.startswith("#")]


def j2_propagate(state_km: np.ndarray, dt_s: float, step_s: float = 5.0) -> np.ndarray:
    """Kepler + J2 (GTOC9's constants), RK4: the independent flight of a short piece."""
    mu, j2, re = 398600.4418, 1.08262668e-3, 6378.137

    def f(y):
        r = y[:3]
        r2 = r @ r
        rn = math.sqrt(r2)
        z2 = r[2] ** 2 / r2
        k = -1.5 * j2 * mu * re * re / (r2 * r2 * rn)
        a = -mu / (r2 * rn) * r + k * np.array([r[0] * (1 - 5 * z2), r[1] * (1 - 5 * z2), r[2] * (3 - 5 * z2)])
        return np.concatenate([y[3:], a])

    n = max(1, math.ceil(abs(dt_s) / step_s))
    h = dt_s / n
    y = state_km.astype(float)
    for _ in range(n):
        k1 = f(y)
        k2 = f(y + h / 2 * k1)
        k3 = f(y + h / 2 * k2)
        k4 = f(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def at_time(driver, t_s: float) -> dict:
    """The page at exactly `t_s` (the slider's own value may round an epoch off a boundary)."""
    return driver.execute_script("window.kesslerView.setTime(arguments[0]); return window.kesslerView.chaser();", t_s)


def test_the_view_of_a_fleet_folder_in_a_real_browser(run_cli, tmp_path):
    """The shipped GTOC9 campaign (docs/gtoc9/best): every mission on the page, the spacecraft
    where its mission file puts it (at its events, and inside short pieces flown here under
    Kepler + J2), none between missions, and the Earth and orbits drawn."""
    page = tmp_path / "fleet.html"
    done = run_cli("view", BEST, "--out", page)
    assert "1 plan" in done.stderr
    files = sorted(BEST.glob("mission-*.txt"))
    missions = [mission_events(f) for f in files]
    data = json.loads(page.read_text().split('id="kessler-data">', 1)[1].split("</script>", 1)[0])
    assert data["kind"] == "fleet"
    t0 = 23467.0  # GTOC9's window opens at MJD2000 23467 (t0 of the page)
    assert data["t0_utc"].startswith("2064-04-01")
    driver = browser()
    try:
        open_page(driver, page)
        assert severe(driver) == []
        stats = driver.execute_script("return window.kesslerView.canvasStats()")
        assert stats["webgl"] and stats["lit"] > 0.03, stats
        shown = driver.execute_script("return window.kesslerView.missions()")
        assert len(shown) == len(files) > 1
        assert sum(len(m["targets"]) for m in shown) == 123
        # The page's costs are the checker's: J = Σ missions (check.txt ends with it).
        j_checked = float((BEST / "check.txt").read_text().strip().splitlines()[-1].split()[2])
        assert abs(sum(m["cost_meur"] for m in shown) - j_checked) < 0.01
        rng = random.Random(7)
        for k, events in enumerate(missions):
            # Each event's epoch: the spacecraft at the file's state (the state before it).
            for ev in rng.sample(events, min(3, len(events))):
                t = (ev[0] - t0) * 86400
                got = at_time(driver, t)
                assert got["spacecraft"] == k, (files[k].name, got)
                err = math.dist(got["position_km"], [x / 1000 for x in ev[1:4]])
                assert err < 0.05, (files[k].name, ev[0], err)
            # A quarter into a short piece between two impulses, flown here independently.
            pieces = [(a, b) for a, b in zip(events, events[1:]) if 600 < (b[0] - a[0]) * 86400 < 7200]
            for a, b in rng.sample(pieces, min(2, len(pieces))):
                dt = 0.25 * (b[0] - a[0]) * 86400
                start = np.array(a[1:7]) / 1000 + np.concatenate([[0, 0, 0], np.array(a[7:10]) / 1000])
                want = j2_propagate(start, dt)
                got = at_time(driver, (a[0] - t0) * 86400 + dt)
                assert got["kind"] == "leg", got
                err = math.dist(got["position_km"], want[:3])
                # The page steps two-body from its nearest flown sample (docs/viewer.md).
                assert err < 15.0, (files[k].name, a[0], err)
        # Between two missions no spacecraft flies, and none is drawn.
        gap = 0.5 * (shown[0]["end_s"] + shown[1]["start_s"])
        got = move_slider(driver, gap)
        assert got["kind"] == "idle" and got["position_km"] is None, got
        assert "Between missions" in driver.find_element("id", "leg").text
        assert severe(driver) == []
    finally:
        driver.quit()


def test_a_fleet_folder_exports_one_spacecraft_per_mission(run_cli, tmp_path):
    oem = tmp_path / "fleet.oem"
    run_cli("export", BEST, "--format", "oem", "--step-s", 3600, "--out", oem)
    text = oem.read_text()
    names = {line.split("=", 1)[1].strip() for line in text.splitlines() if line.startswith("OBJECT_ID")}
    files = sorted(BEST.glob("mission-*.txt"))
    assert names == {f"KESSLER-SC-{k:02}" for k in range(1, len(files) + 1)}
    czml = tmp_path / "fleet.czml"
    run_cli("export", BEST, "--format", "czml", "--step-s", 3600, "--out", czml)
    packets = json.loads(czml.read_text())
    craft = [p for p in packets if p["id"].startswith("spacecraft-")]
    assert len(craft) == len(files)
    assert len([p for p in packets if p["id"].startswith("target-")]) == 123
    csv_path = tmp_path / "fleet.csv"
    run_cli("export", BEST, "--format", "csv", "--step-s", 3600, "--out", csv_path)
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    assert {r["spacecraft"] for r in rows} == {str(k) for k in range(1, len(files) + 1)}
    # Each mission's first event is its first rendezvous: the CSV's first state of that
    # spacecraft is there.
    for k, path in enumerate(sorted(BEST.glob("mission-*.txt"))):
        first = mission_events(path)[0]
        row = next(r for r in rows if r["spacecraft"] == str(k + 1))
        err = math.dist([float(row[c]) for c in ("x_km", "y_km", "z_km")], [x / 1000 for x in first[1:4]])
        assert err < 1e-3, (path.name, err)
