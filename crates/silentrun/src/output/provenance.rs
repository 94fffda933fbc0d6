//! What made an output: the silentrun version and the scenario's digest,
//! so a number in a paper can be traced to the exact scenario and build.

use crate::scenario::ScenarioSpec;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The version and scenario an output comes from (flattened into every JSON
/// document silentrun writes outside a run or compare folder, whose
/// manifest.json holds the same).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Provenance {
    /// The silentrun version that wrote the output.
    pub silentrun_version: String,
    /// SHA-256 (lower-case hex, as `sha256sum` prints it) of the scenario file
    /// written beside the output (scenario.resolved.toml, or scenario.toml for
    /// a sweep or a compare): `ScenarioSpec::to_toml` of the scenario used.
    pub scenario_sha256: String,
}

impl Provenance {
    /// The provenance of an output made from `spec`.
    pub fn of(spec: &ScenarioSpec) -> Self {
        Self { silentrun_version: crate::VERSION.to_string(), scenario_sha256: sha256_hex(spec.to_toml().as_bytes()) }
    }
}

/// SHA-256 of `bytes`, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    super::hex(&Sha256::digest(bytes))
}

/// A JSON document with its provenance first: `{silentrun_version,
/// scenario_sha256, …body's keys}`.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WithProvenance<T> {
    /// Where the document comes from.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The document.
    #[serde(flatten)]
    pub body: T,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digest_is_sha256_of_the_resolved_toml() {
        // The SHA-256 of "abc" (FIPS 180-2, appendix B.1).
        assert_eq!(sha256_hex(b"abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        let spec = ScenarioSpec::paper_default();
        let p = Provenance::of(&spec);
        assert_eq!(p.scenario_sha256, sha256_hex(spec.to_toml().as_bytes()));
        assert_eq!(p.silentrun_version, crate::VERSION);
    }
}
