//! The real catalogs in testdata/data: every file loads with the object count of its
//! SOURCES.md, SGP4 states agree with python-sgp4, and the OMM forms give the same states.

use std::path::PathBuf;

use kessler_orbits::catalog::CatalogFormat;
use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions};

fn testdata(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data")
        .join(name)
}

/// (file, object count) as listed in testdata/data/SOURCES.md.
const FILES: [(&str, usize); 9] = [
    ("iridium-33-debris-2026-02-10.tle", 110),
    ("iridium-33-debris-2025-02-15.tle", 119),
    ("cosmos-2251-debris-2025-02-15.tle", 641),
    ("iridium-33-debris-2021-10-02.tle", 332),
    ("cosmos-2251-debris-2021-10-02.tle", 1048),
    ("iridium-33-debris-2021-01-30.tle", 321),
    ("iridium-33-debris-2017-03-06.tle", 319),
    (
        "leo-debris-mixed-cosmos2251-iridium33-fengyun-2022-03-09.tle",
        499,
    ),
    ("full-catalog-all-2020-05-24.tle", 19084),
];

#[test]
fn every_shared_file_loads_with_its_documented_count() {
    for (name, count) in FILES {
        let c = Catalog::load(&testdata(name), LoadOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(c.objects.len(), count, "{name}");
        assert!(c.skipped.is_empty());
        assert_eq!(c.format, CatalogFormat::Tle);
        assert!(
            c.objects.iter().all(|o| o.name.is_some()),
            "{name}: 3LE names"
        );
    }
}

#[test]
fn names_without_zero_prefix() {
    let c = Catalog::load(
        &testdata("leo-debris-mixed-cosmos2251-iridium33-fengyun-2022-03-09.tle"),
        LoadOptions::default(),
    )
    .unwrap();
    assert!(
        c.objects
            .iter()
            .all(|o| !o.name.as_deref().unwrap_or("").starts_with("0 "))
    );
}

#[test]
fn teme_states_match_python_sgp4_to_a_metre() {
    let text = include_str!("data/sgp4-python-reference.csv");
    let mut catalogs = std::collections::HashMap::new();
    let mut checked = 0;
    let mut worst_m: f64 = 0.0;
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let catalog = catalogs
            .entry(f[0].to_string())
            .or_insert_with(|| Catalog::load(&testdata(f[0]), LoadOptions::default()).unwrap());
        let norad: u32 = f[1].parse().unwrap();
        let t = parse_utc(f[2]).unwrap();
        let v: Vec<f64> = f[3..9].iter().map(|x| x.parse().unwrap()).collect();
        let obj = catalog.find(norad).unwrap();
        let s = obj.ephemeris.state_at(&t).unwrap();
        let dr = (s.position_km - glam::DVec3::new(v[0], v[1], v[2])).length() * 1000.0;
        let dv = (s.velocity_km_s - glam::DVec3::new(v[3], v[4], v[5])).length() * 1000.0;
        assert!(dr < 1.0, "{line}: position off by {dr} m");
        assert!(dv < 1e-3, "{line}: velocity off by {dv} m/s");
        worst_m = worst_m.max(dr);
        checked += 1;
    }
    assert!(checked > 400, "only {checked} reference states");
    eprintln!("{checked} states, worst position difference {worst_m:.3e} m");
}

/// Writes the catalog as Celestrak OMM JSON and CSV (the keyword layout of Celestrak's GP API).
fn to_omm(catalog: &Catalog) -> (String, String) {
    let mut json = Vec::new();
    let mut csv = String::from(
        "OBJECT_NAME,OBJECT_ID,EPOCH,MEAN_MOTION,ECCENTRICITY,INCLINATION,RA_OF_ASC_NODE,ARG_OF_PERICENTER,MEAN_ANOMALY,EPHEMERIS_TYPE,CLASSIFICATION_TYPE,NORAD_CAT_ID,ELEMENT_SET_NO,REV_AT_EPOCH,BSTAR,MEAN_MOTION_DOT,MEAN_MOTION_DDOT\n",
    );
    for o in &catalog.objects {
        let e = &o.elements;
        let epoch = e.datetime.format("%Y-%m-%dT%H:%M:%S%.6f").to_string();
        let name = o.name.clone().unwrap_or_default();
        json.push(serde_json::json!({
            "OBJECT_NAME": name, "OBJECT_ID": e.international_designator, "EPOCH": epoch,
            "MEAN_MOTION": e.mean_motion, "ECCENTRICITY": e.eccentricity,
            "INCLINATION": e.inclination, "RA_OF_ASC_NODE": e.right_ascension,
            "ARG_OF_PERICENTER": e.argument_of_perigee, "MEAN_ANOMALY": e.mean_anomaly,
            "EPHEMERIS_TYPE": 0, "CLASSIFICATION_TYPE": "U", "NORAD_CAT_ID": o.norad,
            "ELEMENT_SET_NO": e.element_set_number, "REV_AT_EPOCH": e.revolution_number,
            "BSTAR": e.drag_term, "MEAN_MOTION_DOT": e.mean_motion_dot,
            "MEAN_MOTION_DDOT": e.mean_motion_ddot,
        }));
        csv.push_str(&format!(
            "\"{}\",{},{},{},{},{},{},{},{},0,U,{},{},{},{},{},{}\n",
            name,
            e.international_designator.clone().unwrap_or_default(),
            epoch,
            e.mean_motion,
            e.eccentricity,
            e.inclination,
            e.right_ascension,
            e.argument_of_perigee,
            e.mean_anomaly,
            o.norad,
            e.element_set_number,
            e.revolution_number,
            e.drag_term,
            e.mean_motion_dot,
            e.mean_motion_ddot
        ));
    }
    (serde_json::to_string_pretty(&json).unwrap(), csv)
}

#[test]
fn omm_json_and_csv_give_the_same_states_as_tle() {
    let tle = Catalog::load(
        &testdata("iridium-33-debris-2021-10-02.tle"),
        LoadOptions::default(),
    )
    .unwrap();
    let (json, csv) = to_omm(&tle);
    let from_json = Catalog::from_text(&json, "gp.json", LoadOptions::default()).unwrap();
    let from_csv = Catalog::from_text(&csv, "gp.csv", LoadOptions::default()).unwrap();
    assert_eq!(from_json.format, CatalogFormat::OmmJson);
    assert_eq!(from_csv.format, CatalogFormat::OmmCsv);
    assert_eq!(from_json.objects.len(), tle.objects.len());
    assert_eq!(from_csv.objects.len(), tle.objects.len());
    let t = parse_utc("2021-10-03T06:00:00Z").unwrap();
    for ((a, b), c) in tle
        .objects
        .iter()
        .zip(&from_json.objects)
        .zip(&from_csv.objects)
    {
        assert_eq!(a.norad, b.norad);
        assert_eq!(a.norad, c.norad);
        assert_eq!(a.name, b.name);
        let sa = a.ephemeris.state_at(&t).unwrap();
        for other in [b, c] {
            let so = other.ephemeris.state_at(&t).unwrap();
            // OMM epochs carry microseconds, TLE epochs 1e-8 day: a few mm at most.
            assert!(
                (sa.position_km - so.position_km).length() < 1e-5,
                "{}",
                a.norad
            );
        }
    }
}
