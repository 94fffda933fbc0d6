//! A compare folder, written and read back by [`CompareOutput`].

use super::{KeyOrder, create_dir, read_json, write_atomic, write_atomic_with, write_json};
use crate::error::{Error, Result};
use crate::experiment::{CompareReport, OptimalSummary};
use crate::registry::Registry;
use crate::scenario::ScenarioSpec;
use std::path::{Path, PathBuf};

/// A compare folder: compare.json and compare.md (the report), optimal.json
/// (when the optimal references ran), scenario.toml (the scenario compared)
/// and scenarios/run-NNN.resolved.toml (each run's explicit draw, which
/// `silentrun run --run-index NNN` reruns).
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOutput {
    /// The folder it was read from (None: built in memory).
    pub dir: Option<PathBuf>,
    /// The scenario compared, as given.
    pub spec: ScenarioSpec,
    /// compare.json, with each run's explicit scenario.
    pub report: CompareReport,
    /// optimal.json, when `compare --optimal` wrote one.
    pub optimal: Option<OptimalSummary>,
}

/// The explicit scenario of run `r`, beside the report.
fn run_scenario(dir: &Path, r: usize) -> PathBuf {
    dir.join("scenarios").join(format!("run-{r:03}.resolved.toml"))
}

fn parse_toml(path: &Path, registry: &Registry) -> Result<ScenarioSpec> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read the compare's scenario", e))?;
    ScenarioSpec::from_toml_str_in(&text, &path.display().to_string(), registry)
}

impl CompareOutput {
    /// The folder of a compare in memory.
    pub fn new(spec: ScenarioSpec, report: CompareReport, optimal: Option<OptimalSummary>) -> Self {
        Self { dir: None, spec, report, optimal }
    }

    /// The report and the optimal summary as Markdown (compare.md).
    pub fn markdown(&self) -> String {
        let mut md = self.report.to_markdown();
        if let Some(opt) = &self.optimal {
            md += &opt.to_markdown();
        }
        md
    }

    /// Writes the compare folder `dir` (created if missing; every file atomically,
    /// manifest.json last).
    pub fn write(&self, dir: &Path) -> Result<()> {
        create_dir(dir)?;
        write_json(&dir.join("compare.json"), &self.report, KeyOrder::Declared)?;
        if let Some(opt) = &self.optimal {
            write_json(&dir.join("optimal.json"), opt, KeyOrder::Declared)?;
        }
        write_atomic(&dir.join("compare.md"), self.markdown().as_bytes())?;
        write_atomic_with(&dir.join("scenario.toml"), |w| self.spec.write_toml(w))?;
        create_dir(&dir.join("scenarios"))?;
        let mut files: Vec<String> = ["compare.json", "compare.md", "scenario.toml"].map(String::from).into();
        if self.optimal.is_some() {
            files.push("optimal.json".into());
        }
        for (r, s) in self.report.scenarios.iter().enumerate() {
            write_atomic_with(&run_scenario(dir, r), |w| s.write_toml(w))?;
            files.push(format!("scenarios/run-{r:03}.resolved.toml"));
        }
        // Last: the folder is complete only once its manifest lists it.
        super::write_manifest(dir, "compare", &files)
    }

    /// Reads a compare folder of the built-in strategies and vehicle models.
    pub fn load(dir: &Path) -> Result<Self> {
        Self::load_in(dir, &Registry::builtin())
    }

    /// Reads a compare folder, its scenarios' names checked against `registry`.
    pub fn load_in(dir: &Path, registry: &Registry) -> Result<Self> {
        super::check_manifest(dir, "compare")?;
        let path = dir.join("compare.json");
        if !path.is_file() {
            let e = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
            return Err(Error::io(&path, "read the compare report (is this a `silentrun compare` output folder?)", e));
        }
        let mut report: CompareReport = read_json(&path, "a compare report")?;
        if report.summary.is_empty() {
            return Err(Error::Data {
                file: path.display().to_string(),
                message: "the summary lists no strategy".into(),
            });
        }
        let opt_path = dir.join("optimal.json");
        let optimal = if opt_path.is_file() {
            Some(read_json(&opt_path, "an optimal summary of `compare --optimal`")?)
        } else {
            None
        };
        let spec = parse_toml(&dir.join("scenario.toml"), registry)?;
        report.scenarios =
            (0..report.runs).map(|r| parse_toml(&run_scenario(dir, r), registry)).collect::<Result<_>>()?;
        Ok(Self { dir: Some(dir.to_path_buf()), spec, report, optimal })
    }
}
