//! Planner specifications on the command line: `NAME` or `NAME[key=value;key=value]`, read by
//! the one planner registry of the library ([`kessler_learn::registry`]).

use std::path::{Path, PathBuf};

use anyhow::Result;
use kessler_planners::{NamedPlanner, Objective};

/// Every planner of a comma-separated list (or `all`), built once for `objective`; `policy` is
/// the `ppo` planners' default policy file (`--policy`).
pub fn build_list(
    list: &str,
    policy: Option<&Path>,
    objective: Objective,
) -> Result<Vec<NamedPlanner>> {
    Ok(kessler_learn::registry(policy).build_list(list, objective)?)
}

/// The files that a planner list reads through its options (`ppo[policy=FILE]`,
/// `ppo-search[guide=FILE]`, `local[start=…]` nested the same way): every string option value
/// that names an existing file. An output must never be one of them.
pub fn option_files(list: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for text in kessler_planners::registry::split_list(list) {
        let Ok(spec) = kessler_planners::PlannerSpec::parse(&text) else {
            continue;
        };
        for value in spec.options.values() {
            if let Some(s) = value.as_str() {
                let path = PathBuf::from(s);
                if path.is_file() {
                    out.push(path);
                }
                // A nested planner (`start=ppo[policy=F]`) names its own files.
                out.extend(option_files(s));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_files_a_planner_list_reads_are_found() {
        let dir = std::env::temp_dir().join(format!("kessler-spec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("pol.json");
        std::fs::write(&f, "{}").unwrap();
        let list = format!(
            "greedy,ppo[policy={0}],ppo-search[guide=plane],local[start=ppo[policy={0}]]",
            f.display()
        );
        let files = option_files(&list);
        assert_eq!(files, vec![f.clone(), f.clone()]);
        assert!(option_files("greedy,beam[width=4]").is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
