//! Where a command's catalog comes from: a file given by the user (or, with no `--catalog`,
//! the built-in synthetic cloud).

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, ValueEnum};
use kessler_orbits::catalog::CatalogFormat;
use kessler_orbits::{Catalog, LoadOptions};

/// `--catalog FILE` and how to read it.
#[derive(Args, Debug, Clone)]
pub struct CatalogArgs {
    /// Catalog file (TLE, 3LE, OMM JSON or OMM CSV) [default: the built-in synthetic cloud].
    #[arg(long)]
    pub catalog: Option<PathBuf>,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
pub enum FormatArg {
    Tle,
    OmmJson,
    OmmCsv,
}

/// How to read a catalog file.
#[derive(Args, Debug, Clone)]
pub struct LoadArgs {
    /// Load the good records and report the bad ones instead of failing on the first.
    #[arg(long)]
    pub skip_bad: bool,
    /// Catalog format (detected from the content when omitted).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
}

impl LoadArgs {
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            skip_bad: self.skip_bad,
            format: self.format.map(|f| match f {
                FormatArg::Tle => CatalogFormat::Tle,
                FormatArg::OmmJson => CatalogFormat::OmmJson,
                FormatArg::OmmCsv => CatalogFormat::OmmCsv,
            }),
        }
    }
}

/// Loads the catalog named by `--catalog`, or the built-in one.
pub fn resolve_catalog(args: &CatalogArgs) -> Result<Catalog> {
    load_catalog_or_builtin(args.catalog.as_deref(), args.load.options())
}

/// Loads `path`, or — with no path — the built-in synthetic Iridium 33 cloud, saying so on
/// stderr (so that JSON on stdout stays clean).
pub fn load_catalog_or_builtin(path: Option<&Path>, options: LoadOptions) -> Result<Catalog> {
    match path {
        Some(p) => load_catalog(p, options),
        None => {
            eprintln!(
                "note: no catalog given: using the {}",
                kessler_synth::default_dataset().description
            );
            Ok(kessler_synth::default_catalog()?)
        }
    }
}

/// Loads a catalog file; under `skip_bad` the skipped records are reported on stderr.
pub fn load_catalog(path: &Path, options: LoadOptions) -> Result<Catalog> {
    let catalog = Catalog::load(path, options)?;
    report_skipped(&catalog);
    Ok(catalog)
}

fn report_skipped(catalog: &Catalog) {
    if catalog.skipped.is_empty() {
        return;
    }
    eprintln!(
        "warning: {} bad record(s) skipped in {}:",
        catalog.skipped.len(),
        catalog.source
    );
    for s in &catalog.skipped {
        eprintln!("  {s}");
    }
}

/// How a summary names the catalog of `args`: its path, or the built-in data's description.
pub fn catalog_label(args: &CatalogArgs) -> String {
    args.catalog.as_ref().map_or_else(
        || kessler_synth::default_dataset().description.to_string(),
        |p| p.display().to_string(),
    )
}

/// The catalogs of a campaign command: `--catalog FILE`, or the built-in real Iridium 33 and
/// Cosmos 2251 files (`kessler_eval::campaign_catalogs`), each with its label.
pub fn campaign_catalogs(args: &CatalogArgs) -> Result<Vec<(String, Catalog)>> {
    Ok(match &args.catalog {
        Some(_) => vec![(catalog_label(args), resolve_catalog(args)?)],
        None => kessler_eval::campaign_catalogs()?,
    })
}
