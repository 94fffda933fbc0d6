//! Helpers shared by the CLI's integration tests (each test file is its own crate, so each uses
//! a part of this module).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `silentrun` binary.
pub fn silentrun(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A short version of the default scenario (1 h, goals 5–6 km away, none contested), written into `dir`.
pub fn short_scenario(dir: &Path) -> PathBuf {
    let text = silentrun::scenario::DEFAULT_SCENARIO_TOML
        .replace("end_s = 21600.0", "end_s = 3600.0")
        .replace("goal_distance_km = [30.0, 34.5]", "goal_distance_km = [5.0, 6.0]")
        // Goals 5–6 km away cannot be contested: from a quiet start to a quiet goal, a straight
        // run that meets θ is at least 8 km long.
        .replace("contested_fraction = 0.6", "contested_fraction = 0.0");
    let p = dir.join("short.toml");
    std::fs::write(&p, text).unwrap();
    p
}
