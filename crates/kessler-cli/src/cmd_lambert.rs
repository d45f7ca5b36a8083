//! `kessler lambert --input IN.csv --output OUT.csv`: batch Lambert solves.
//!
//! Input columns (any order, extra columns ignored): `case_id, mu_km3_s2, r1_x_km, r1_y_km,
//! r1_z_km, r2_x_km, r2_y_km, r2_z_km, tof_s, prograde, max_revs`. `prograde` = 1 asks for an
//! arc with positive z angular momentum, 0 for negative (pykep's convention, SPEC §9).
//!
//! Output: one row per solution, `case_id, revs, v1_x_km_s, v1_y_km_s, v1_z_km_s, v2_x_km_s,
//! v2_y_km_s, v2_z_km_s, error`, in input order; within a case the single-revolution arc, then
//! for each revolution count the long-period and the short-period arc. A case without a
//! solution (collinear positions, non-positive time of flight, ...) gives one row with empty
//! `revs` and velocities and the reason in `error`, so one bad geometry does not sink a batch.
//!
//! Malformed input (missing column, unparsable or non-finite number, wrong field count) is an
//! error naming the file and line, and nothing is written: the whole input is parsed before
//! anything is solved, and the output is written atomically.

use std::path::PathBuf;

use anyhow::{Context, Result};
use glam::DVec3;
use kessler_transfers::lambert::solve_lambert_each;
use kessler_transfers::lambert_csv::{LambertCase, OUTPUT_COLUMNS, parse_cases};

/// Arguments of `kessler lambert`.
#[derive(clap::Args, Debug)]
pub struct LambertArgs {
    /// Input CSV with columns case_id,mu_km3_s2,r1_x_km,r1_y_km,r1_z_km,r2_x_km,r2_y_km,
    /// r2_z_km,tof_s,prograde,max_revs (extra columns are ignored).
    #[arg(long)]
    pub input: PathBuf,
    /// Output CSV: one row per solution (case_id,revs,v1_*_km_s,v2_*_km_s,error).
    #[arg(long)]
    pub output: PathBuf,
    /// Replace the output if it exists (an input is never replaced).
    #[arg(long)]
    pub force: bool,
}

/// Runs the command: parse all of `args.input`, solve every case, write `args.output`.
pub fn run(args: &LambertArgs) -> Result<()> {
    kessler_io::check_output(&args.output, args.force, &[&args.input])?;
    let bytes = std::fs::read(&args.input)
        .with_context(|| format!("cannot read {}", args.input.display()))?;
    let cases = parse_cases(&bytes, &args.input)?;
    let out = solve_all(&cases)?;
    crate::output::write_atomic(&args.output, &out)
}

/// Solves every case and renders the output CSV.
fn solve_all(cases: &[LambertCase]) -> Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(OUTPUT_COLUMNS)?;
    for case in cases {
        let direction = if case.prograde { DVec3::Z } else { -DVec3::Z };
        // A case that cannot be solved at all is one error row; a failed branch gets its own
        // row and the case's other solutions are kept.
        let arcs = solve_lambert_each(
            case.r1_km,
            case.r2_km,
            case.tof_s,
            case.mu_km3_s2,
            direction,
            case.max_revs,
        )
        .unwrap_or_else(|e| vec![Err(e)]);
        for arc in arcs {
            match arc {
                Ok(arc) => {
                    let (v1, v2) = (arc.v1_km_s, arc.v2_km_s);
                    // `{}` prints the shortest text that parses back to the same f64.
                    writer.write_record([
                        case.case_id.clone(),
                        arc.revs.to_string(),
                        v1.x.to_string(),
                        v1.y.to_string(),
                        v1.z.to_string(),
                        v2.x.to_string(),
                        v2.y.to_string(),
                        v2.z.to_string(),
                        String::new(),
                    ])?;
                }
                Err(e) => {
                    let mut row = vec![String::new(); OUTPUT_COLUMNS.len()];
                    row[0].clone_from(&case.case_id);
                    row[1] = branch_revs(&e).map_or_else(String::new, |r| r.to_string());
                    row[OUTPUT_COLUMNS.len() - 1] = e.to_string();
                    writer.write_record(&row)?;
                }
            }
        }
    }
    writer
        .into_inner()
        .map_err(|e| anyhow::anyhow!("cannot render the output CSV: {}", e.error()))
}

/// The revolution count of a failed branch.
fn branch_revs(e: &kessler_transfers::LambertSolveError) -> Option<u32> {
    use kessler_transfers::LambertSolveError as E;
    match e {
        E::NoConvergence { revs } | E::NonFiniteSolution { revs } | E::NotSolved { revs, .. } => {
            Some(*revs)
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kessler_transfers::lambert_csv::INPUT_COLUMNS;
    use std::path::Path;

    const HEADER: &str =
        "case_id,mu_km3_s2,r1_x_km,r1_y_km,r1_z_km,r2_x_km,r2_y_km,r2_z_km,tof_s,prograde,max_revs";

    fn reference_csv() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../testdata/reference/lambert-pykep-leo.csv")
    }

    /// Writes `text` as the input file, runs the command, returns the result and the output
    /// path (which must not exist when the command failed).
    fn run_on(text: &str) -> (Result<()>, tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.csv");
        let output = dir.path().join("out.csv");
        std::fs::write(&input, text).unwrap();
        let result = run(&LambertArgs {
            input,
            output: output.clone(),
            force: false,
        });
        if result.is_err() {
            assert!(!output.exists(), "output written despite an error");
        }
        (result, dir, output)
    }

    fn read_rows(path: &Path) -> Vec<csv::StringRecord> {
        let mut r = csv::Reader::from_path(path).unwrap();
        assert_eq!(
            r.headers().unwrap(),
            &csv::StringRecord::from(OUTPUT_COLUMNS.to_vec())
        );
        r.records().map(Result::unwrap).collect()
    }

    /// Derives an input from the pykep reference (one row per case, max_revs = the case's
    /// highest revolution count) and checks the output reproduces it.
    #[test]
    fn reproduces_a_derived_reference_input() {
        let mut reader = csv::Reader::from_path(reference_csv()).unwrap();
        let h = reader.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|x| x == n).unwrap();
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        let ids: Vec<String> = {
            let mut v: Vec<String> = rows.iter().map(|r| r[col("case_id")].to_string()).collect();
            v.dedup();
            v.truncate(60);
            v
        };
        let mut input = format!("{HEADER},comment\n");
        let mut expected: Vec<(String, u32, [f64; 6])> = Vec::new();
        for id in &ids {
            let case_rows: Vec<&csv::StringRecord> =
                rows.iter().filter(|r| &r[col("case_id")] == id).collect();
            let max_revs = case_rows
                .iter()
                .map(|r| r[col("revs")].parse::<u32>().unwrap())
                .max()
                .unwrap();
            let r = case_rows[0];
            // The input columns between case_id and max_revs, copied from the reference row.
            let geom: Vec<&str> = INPUT_COLUMNS[1..INPUT_COLUMNS.len() - 1]
                .iter()
                .map(|n| &r[col(n)])
                .collect();
            input.push_str(&format!(
                "{id},{},{max_revs},extra column\n",
                geom.join(",")
            ));
            for r in case_rows {
                let v: Vec<f64> = [
                    "v1_x_km_s",
                    "v1_y_km_s",
                    "v1_z_km_s",
                    "v2_x_km_s",
                    "v2_y_km_s",
                    "v2_z_km_s",
                ]
                .iter()
                .map(|n| r[col(n)].parse().unwrap())
                .collect();
                expected.push((
                    id.clone(),
                    r[col("revs")].parse().unwrap(),
                    v.try_into().unwrap(),
                ));
            }
        }
        let (result, _dir, output) = run_on(&input);
        result.unwrap();
        let got = read_rows(&output);
        assert_eq!(got.len(), expected.len());
        for row in &got {
            assert_eq!(&row[8], "", "unexpected error: {row:?}");
            let v: Vec<f64> = (2..8).map(|k| row[k].parse().unwrap()).collect();
            let revs: u32 = row[1].parse().unwrap();
            let matched = expected.iter().any(|(id, rv, e)| {
                id == &row[0] && *rv == revs && e.iter().zip(&v).all(|(a, b)| (a - b).abs() < 1e-6)
            });
            assert!(matched, "no pykep solution matches {row:?}");
        }
    }

    #[test]
    fn the_reference_file_itself_names_the_missing_column() {
        let dir = tempfile::tempdir().unwrap();
        let output = dir.path().join("out.csv");
        let err = run(&LambertArgs {
            input: reference_csv(),
            output: output.clone(),
            force: false,
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("missing column max_revs"), "{err}");
        assert!(err.contains("lambert-pykep-leo.csv"), "{err}");
        assert!(!output.exists());
    }

    #[test]
    fn unsolvable_case_gives_an_error_row_and_the_rest_is_solved() {
        let text = format!(
            "{HEADER}\n\
             a,398600.4418,7000,0,0,14000,0,0,3000,1,0\n\
             b,398600.4418,7000,0,0,0,7000,0,1500,1,0\n\
             c,398600.4418,7000,0,0,0,7000,0,-5,0,2\n\
             d,398600.4418,7000,0,0,0,7000,0,1500,0,99\n"
        );
        let (result, _dir, output) = run_on(&text);
        result.unwrap();
        let rows = read_rows(&output);
        assert_eq!(rows.len(), 4);
        assert_eq!(&rows[0][0], "a");
        assert!((1..8).all(|k| rows[0][k].is_empty()));
        assert!(rows[0][8].contains("collinear"), "{:?}", rows[0]);
        assert_eq!(&rows[1][0], "b");
        assert_eq!(&rows[1][1], "0");
        assert_eq!(&rows[1][8], "");
        // Counter-clockwise about +z from +x to +y: v1 has a positive y component.
        assert!(rows[1][3].parse::<f64>().unwrap() > 0.0);
        assert!(rows[2][8].contains("time of flight"), "{:?}", rows[2]);
        assert!(rows[3][8].contains("max_revs 99"), "{:?}", rows[3]);
    }

    #[test]
    fn bad_rows_are_errors_with_file_and_line() {
        let good = "x,398600.4418,7000,0,0,0,7000,0,1500,1,0";
        let cases = [
            (
                format!("{HEADER}\n{good}\ny,398600.4418,7000,0,0,0,abc,0,1500,1,0\n"),
                ":3",
                "r2_y_km",
            ),
            (
                format!("{HEADER}\n{good}\n{good}\nz,398600.4418,7000,0\n"),
                ":4",
                "expected 11 fields",
            ),
            (
                format!("{HEADER}\ny,398600.4418,7000,0,0,0,7000,0,NaN,1,0\n"),
                ":2",
                "not a finite number",
            ),
            (
                format!("{HEADER}\ny,398600.4418,7000,0,0,0,7000,0,1500,2,0\n"),
                ":2",
                "prograde",
            ),
            (
                format!("{HEADER}\ny,398600.4418,7000,0,0,0,7000,0,1500,1,-1\n"),
                ":2",
                "max_revs",
            ),
            (
                format!("{HEADER}\ny,398600.4418,7000,0,0,0,7000,0,,1,0\n"),
                ":2",
                "tof_s",
            ),
            (
                format!("{HEADER}\n,398600.4418,7000,0,0,0,7000,0,1500,1,0\n"),
                ":2",
                "case_id",
            ),
        ];
        for (text, line, what) in cases {
            let (result, _dir, _) = run_on(&text);
            let err = result.unwrap_err().to_string();
            assert!(err.contains(&format!("in.csv{line}:")), "{err}");
            assert!(err.contains(what), "{err}");
        }
    }

    #[test]
    fn header_problems_are_errors() {
        let (result, _dir, _) = run_on("");
        assert!(result.unwrap_err().to_string().contains("empty input"));
        let (result, _dir, _) = run_on("case_id,tof_s\n1,2\n");
        let err = result.unwrap_err().to_string();
        assert!(err.contains("missing columns mu_km3_s2, r1_x_km"), "{err}");
        let (result, _dir, _) = run_on(&format!("{HEADER},tof_s\n"));
        assert!(
            result
                .unwrap_err()
                .to_string()
                .contains("tof_s appears more than once")
        );
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nope.csv");
        let err = run(&LambertArgs {
            input: missing,
            output: dir.path().join("out.csv"),
            force: false,
        })
        .unwrap_err();
        assert!(format!("{err:#}").contains("nope.csv"));
    }

    #[test]
    fn header_only_gives_header_only() {
        let (result, _dir, output) = run_on(&format!("{HEADER}\n"));
        result.unwrap();
        assert!(read_rows(&output).is_empty());
    }
}
