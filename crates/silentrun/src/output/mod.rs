//! The output layer: every file silentrun writes, written and read back by
//! one type per folder.
//!
//! - [`RunOutput`]: a run folder (trajectories.csv, sensors.csv,
//!   obstacles.csv, metrics.json, scenario.resolved.toml), written by
//!   [`RunOutput::write`] and read by [`RunOutput::load`];
//! - [`geo`]: run.geojson, the run in WGS84 longitude and latitude;
//! - [`documents`]: the files of `optimal`, `breach` and `sweep`, as text;
//! - [`Provenance`]: the version and scenario digest every output records;
//! - [`CompareOutput`]: a compare folder (compare.json, compare.md,
//!   optimal.json, scenario.toml, scenarios/run-NNN.resolved.toml);
//! - [`csv_rows`]: the CSV records, through the `csv` crate and serde (the
//!   trajectories' rows through [`csv_rows::CsvRow`], the same text), their
//!   numbers written by `number_text` (std's text, without std's float formatting);
//! - [`StagedFolder`]: a command writes into a locked staging folder beside
//!   its target and renames it into place when complete; every folder ends
//!   with a [`Manifest`] that readers check ([`check_manifest`]);
//! - [`write_atomic`] / [`write_atomic_with`] (streamed) / [`write_json`]: every file goes to a temporary name in
//!   its folder and is renamed into place, so a failed or interrupted run
//!   never leaves a partial file (each flushed to disk before its rename,
//!   except a run folder's data files: its manifest keeps their SHA-256
//!   instead, digested as they are written).
//!
//! Figures are drawn from these types (see [`crate::figures`]), so drawing
//! right after a run and drawing later from its folder give the same bytes.

mod compare;
pub mod csv_rows;
pub mod documents;
mod folder;
pub mod geo;
mod number_text;
mod progress;
mod provenance;
mod run;

pub use compare::CompareOutput;
pub use folder::{
    Existing, MANIFEST, Manifest, ManifestFile, StagedFolder, check_manifest, list_files, write_manifest,
};
pub use progress::{PROGRESS_DIR, ProgressStore};
pub use provenance::{Provenance, WithProvenance, sha256_hex};
pub use run::{GEOJSON_FILE, RECORD_CHUNK_ROWS, RUN_FILES, RunMetrics, RunOutput, VehicleSeries};

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes what `write` writes to `path` atomically (temporary file + rename),
/// through a buffer: a large text (a scenario of many sensors) goes to the
/// file as it is produced, never whole in memory. The file is on disk
/// before it takes its name.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    write_file(path, true, write).map(|_| ())
}

/// [`write_atomic_with`] without flushing the file to disk: for the data files
/// of a folder whose manifest lists their SHA-256 (a file that had not
/// reached the disk whole when the power went fails its digest, and every
/// reader refuses the folder), so that a run's files are not each waited for.
/// Returns the file's length and SHA-256, digested as the bytes go out (no
/// second read).
pub(crate) fn write_unsynced_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<FileDigest> {
    write_file(path, false, write)
}

/// A written file's length and SHA-256 (hex).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct FileDigest {
    pub bytes: u64,
    pub sha256: String,
}

/// A file that digests what is written to it: under the buffer, so the
/// hasher sees large blocks still in cache.
struct DigestingFile {
    file: std::fs::File,
    hasher: sha2::Sha256,
    bytes: u64,
}

impl Write for DigestingFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        sha2::Digest::update(&mut self.hasher, &buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

fn write_file(
    path: &Path,
    sync: bool,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<FileDigest> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let file = DigestingFile { file: std::fs::File::create(&tmp)?, hasher: sha2::Digest::new(), bytes: 0 };
        let mut f = std::io::BufWriter::with_capacity(1 << 16, file);
        write(&mut f)?;
        let f = f.into_inner().map_err(|e| e.into_error())?;
        if sync {
            f.file.sync_all()?;
        }
        std::fs::rename(&tmp, path)?;
        Ok(FileDigest { bytes: f.bytes, sha256: hex(&sha2::Digest::finalize(f.hasher)) })
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, "write the output file", e)
    })
}

/// Lower-case hex of `bytes`, as `sha256sum` prints a digest (manifests and
/// provenance; the currents cache keeps its own, below this module).
pub(crate) fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut text = String::with_capacity(2 * bytes.len());
    for b in bytes {
        text.push(DIGITS[usize::from(b >> 4)] as char);
        text.push(DIGITS[usize::from(b & 15)] as char);
    }
    text
}

/// How a JSON report orders its keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyOrder {
    /// As the type declares its fields (compare.json, breach.json).
    Declared,
    /// Alphabetically at every level (metrics.json, optimal.json).
    Sorted,
}

/// `value` as the pretty JSON with a final newline that silentrun writes.
pub fn json_text<T: serde::Serialize>(value: &T, order: KeyOrder) -> Result<String> {
    match order {
        KeyOrder::Declared => serde_json::to_string_pretty(value),
        // A `serde_json::Value` keeps its keys in a sorted map.
        KeyOrder::Sorted => serde_json::to_value(value).and_then(|v| serde_json::to_string_pretty(&v)),
    }
    .map(|text| text + "\n")
    .map_err(|e| Error::Data { file: "JSON output".into(), message: format!("cannot write JSON: {e}") })
}

/// Writes `value` as pretty JSON with a final newline, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T, order: KeyOrder) -> Result<()> {
    let text = json_text_of(path, value, order)?;
    write_atomic(path, text.as_bytes())
}

/// [`write_json`] without flushing to disk (see [`write_unsynced_with`]).
pub(crate) fn write_json_unsynced<T: serde::Serialize>(path: &Path, value: &T, order: KeyOrder) -> Result<FileDigest> {
    let text = json_text_of(path, value, order)?;
    write_unsynced_with(path, |w| w.write_all(text.as_bytes()))
}

/// [`json_text`], its errors naming `path`.
fn json_text_of<T: serde::Serialize>(path: &Path, value: &T, order: KeyOrder) -> Result<String> {
    json_text(value, order).map_err(|e| match e {
        Error::Data { message, .. } => Error::Data { file: path.display().to_string(), message },
        other => other,
    })
}

/// Reads and parses a JSON file; `what` says what it should be, in errors.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read the output file", e))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::Data { file: path.display().to_string(), message: format!("not {what}: {e}") })
}

/// Creates `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the output folder", e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let bad = dir.path().join("missing-folder").join("x.txt");
        let err = write_atomic(&bad, b"x").unwrap_err().to_string();
        assert!(err.contains("missing-folder"), "{err}");
    }

    #[test]
    fn unsynced_files_are_complete_and_leave_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        for (name, text) in [("a.csv", "1,2\n"), ("b.json", "{}\n")] {
            let digest = write_unsynced_with(&dir.path().join(name), |w| w.write_all(text.as_bytes())).unwrap();
            assert_eq!(digest.bytes, text.len() as u64);
            assert_eq!(digest.sha256, sha256_hex(text.as_bytes()), "the digest of the bytes written");
        }
        assert_eq!(std::fs::read_to_string(dir.path().join("a.csv")).unwrap(), "1,2\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary left");
        let bad = dir.path().join("missing-folder").join("x.csv");
        let err = write_unsynced_with(&bad, |w| w.write_all(b"x")).unwrap_err().to_string();
        assert!(err.contains("missing-folder") && err.contains("write the output file"), "{err}");
    }
}
