//! Output folders that cannot lie.
//!
//! A command never writes into its target folder. [`StagedFolder::begin`]
//! takes a lock beside the target (so a second writer fails at once, with a
//! message), refuses an existing non-empty target unless asked to replace it
//! whole, and opens a staging folder beside it on the same file system; the
//! command writes there, and [`StagedFolder::commit`] renames the finished
//! folder into place. A killed command leaves the target as it was and the
//! staging folder behind, which `--resume` picks up and anything else
//! discards.
//!
//! Each folder type ([`super::RunOutput`], [`super::CompareOutput`]) writes a
//! [`Manifest`] last: its kind and every data file with its length and
//! SHA-256. Readers call [`check_manifest`] first, so a folder cut short,
//! truncated, edited or mixed afterwards is refused instead of read — and so
//! is one whose files had not all reached the disk when the power went (the
//! data files need no flush of their own before the manifest: the digests
//! tell a whole folder from a broken one).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::path::{Path, PathBuf};

/// The manifest's file name in a folder.
pub const MANIFEST: &str = "manifest.json";

/// What a complete folder holds: written last by the folder's writer.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The folder kind (`run`, `compare`).
    pub kind: String,
    /// The silentrun version that wrote it.
    pub silentrun_version: String,
    /// SHA-256 (hex, as `sha256sum` prints it) of the folder's scenario file:
    /// scenario.resolved.toml of a run, scenario.toml of a compare (None: the folder has neither).
    #[serde(default)]
    pub scenario_sha256: Option<String>,
    /// Every data file, relative to the folder (`/`-separated), sorted, with its length in bytes
    /// and its SHA-256.
    pub files: Vec<ManifestFile>,
}

/// One file of a [`Manifest`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ManifestFile {
    /// Path relative to the folder, `/`-separated.
    pub path: String,
    /// Length, bytes.
    pub bytes: u64,
    /// SHA-256 of the file's bytes (hex, as `sha256sum` prints it).
    pub sha256: String,
}

/// SHA-256 (hex) of the file at `path`, read through a buffer.
fn file_sha256(path: &Path) -> std::io::Result<String> {
    use sha2::Digest;
    use std::io::Read;
    let mut file = File::open(path)?;
    let mut hasher = sha2::Sha256::new();
    let mut buf = vec![0u8; 1 << 18];
    loop {
        match file.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => hasher.update(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(super::hex(&hasher.finalize()))
}

/// Writes `dir/manifest.json` listing `files` (relative paths) as they are
/// now: length and SHA-256 of each (the files digested side by side). The
/// manifest itself is flushed to disk before it takes its name.
pub fn write_manifest(dir: &Path, kind: &str, files: &[String]) -> Result<()> {
    use rayon::prelude::*;
    let listed = files
        .par_iter()
        .map(|f| {
            let path = dir.join(f);
            let meta = std::fs::metadata(&path).map_err(|e| Error::io(&path, "list the output file", e))?;
            let sha256 = file_sha256(&path).map_err(|e| Error::io(&path, "read the output file to digest it", e))?;
            Ok(ManifestFile { path: f.clone(), bytes: meta.len(), sha256 })
        })
        .collect::<Result<Vec<_>>>()?;
    write_manifest_of(dir, kind, listed)
}

/// Writes `dir/manifest.json` listing `files` as given (their digests taken
/// as they were written), sorted by path.
pub(crate) fn write_manifest_of(dir: &Path, kind: &str, mut listed: Vec<ManifestFile>) -> Result<()> {
    listed.sort_by(|a, b| a.path.cmp(&b.path));
    let scenario_sha256 = ["scenario.resolved.toml", "scenario.toml"]
        .iter()
        .find_map(|name| listed.iter().find(|f| f.path == *name))
        .map(|f| f.sha256.clone());
    let manifest = Manifest {
        kind: kind.to_string(),
        silentrun_version: crate::VERSION.to_string(),
        scenario_sha256,
        files: listed,
    };
    super::write_json(&dir.join(MANIFEST), &manifest, super::KeyOrder::Declared)
}

/// Checks that `dir` is a complete folder of `kind`: its manifest is there and
/// every file it lists has the listed length and SHA-256 (the files read side
/// by side).
pub fn check_manifest(dir: &Path, kind: &str) -> Result<Manifest> {
    let path = dir.join(MANIFEST);
    let incomplete = |why: String| Error::Data {
        file: dir.display().to_string(),
        message: format!(
            "{why}: this is not a complete `silentrun {kind}` folder (interrupted, cut short or changed \
             after silentrun wrote it); run the command again to rewrite it"
        ),
    };
    if !dir.is_dir() {
        let e = std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder");
        return Err(Error::io(dir, "read the output folder", e));
    }
    if !path.is_file() {
        return Err(incomplete(format!("it has no {MANIFEST}")));
    }
    let value: serde_json::Value = super::read_json(&path, "a silentrun folder manifest")?;
    // A manifest of the versions before file digests lists lengths only: say so, not just what is missing.
    let files = value.get("files").and_then(|f| f.as_array());
    if files.is_some_and(|files| files.iter().any(|f| f.get("sha256").is_none())) {
        return Err(Error::Data {
            file: path.display().to_string(),
            message: format!(
                "lists its files without their SHA-256: the folder was written by an earlier silentrun; \
                 run the `silentrun {kind}` command again to rewrite it"
            ),
        });
    }
    let manifest: Manifest = serde_json::from_value(value).map_err(|e| Error::Data {
        file: path.display().to_string(),
        message: format!("not a silentrun folder manifest: {e}"),
    })?;
    if manifest.kind != kind {
        return Err(Error::Data {
            file: path.display().to_string(),
            message: format!(
                "this is a `silentrun {}` folder, not a `silentrun {kind}` one; pass a {kind} folder",
                manifest.kind
            ),
        });
    }
    for f in &manifest.files {
        let p = dir.join(&f.path);
        match std::fs::metadata(&p) {
            Ok(m) if m.len() == f.bytes => {}
            Ok(m) => return Err(incomplete(format!("{} is {} bytes, its manifest says {}", f.path, m.len(), f.bytes))),
            Err(_) => return Err(incomplete(format!("{} is missing", f.path))),
        }
    }
    {
        use rayon::prelude::*;
        // The first file in the manifest's order that differs, whatever the thread count.
        let digests: Vec<std::io::Result<String>> =
            manifest.files.par_iter().map(|f| file_sha256(&dir.join(&f.path))).collect();
        for (f, digest) in manifest.files.iter().zip(digests) {
            match digest {
                Ok(d) if d == f.sha256 => {}
                Ok(_) => {
                    return Err(incomplete(format!(
                        "{} does not have the SHA-256 its manifest lists (its bytes changed, or never all \
                         reached the disk)",
                        f.path
                    )));
                }
                Err(e) => return Err(Error::io(dir.join(&f.path), "read the file to check its digest", e)),
            }
        }
    }
    Ok(manifest)
}

/// A folder being written: locked, staged beside its target, renamed into
/// place by [`StagedFolder::commit`].
#[derive(Debug)]
pub struct StagedFolder {
    target: PathBuf,
    stage: PathBuf,
    lock_path: PathBuf,
    // Held open: the advisory lock lasts as long as this handle (and dies with the process).
    _lock: File,
}

/// What to do with an existing target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Refuse a non-empty target.
    Refuse,
    /// Replace it whole when the new folder is complete (`--force`).
    Replace,
}

/// The hidden sibling `parent/.name.suffix` of `target`.
fn sibling(target: &Path, suffix: &str) -> Result<PathBuf> {
    let name = target.file_name().ok_or_else(|| Error::Data {
        file: target.display().to_string(),
        message: "an output folder needs a name (not `/`, `.` or `..`); pass --out DIR".into(),
    })?;
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Ok(parent.join(format!(".{}.{suffix}", name.to_string_lossy())))
}

fn non_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).map(|mut d| d.next().is_some()).unwrap_or(false)
}

impl StagedFolder {
    /// Starts writing `target`: locks it, checks it may be written, and opens an
    /// empty staging folder (an earlier interrupted one is discarded).
    pub fn begin(target: &Path, existing: Existing) -> Result<Self> {
        Self::open(target, existing, false)
    }

    /// As [`StagedFolder::begin`], but keeps what an interrupted command left in
    /// the staging folder (`--resume`).
    pub fn resume(target: &Path, existing: Existing) -> Result<Self> {
        Self::open(target, existing, true)
    }

    fn open(target: &Path, existing: Existing, keep: bool) -> Result<Self> {
        if target.exists() && !target.is_dir() {
            return Err(Error::Data {
                file: target.display().to_string(),
                message: "exists and is not a folder; choose another --out".into(),
            });
        }
        if existing == Existing::Refuse && non_empty(target) {
            return Err(Error::Data {
                file: target.display().to_string(),
                message: "the output folder exists and is not empty; pass --force to replace it whole, \
                          or choose another --out"
                    .into(),
            });
        }
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, "create the output folder's parent", e))?;
        let lock_path = sibling(target, "lock")?;
        let lock = Self::lock(&lock_path, target)?;
        let stage = sibling(target, "partial")?;
        if !keep && stage.exists() {
            std::fs::remove_dir_all(&stage)
                .map_err(|e| Error::io(&stage, "remove an interrupted run's staging folder", e))?;
        }
        std::fs::create_dir_all(&stage).map_err(|e| Error::io(&stage, "create the staging folder", e))?;
        // Writable? Fail now, not after the work.
        let probe = stage.join(".probe");
        std::fs::write(&probe, b"").and_then(|_| std::fs::remove_file(&probe)).map_err(|e| {
            Error::io(&stage, "write into the output folder's parent (is it writable? choose another --out)", e)
        })?;
        Ok(Self { target: target.to_path_buf(), stage, lock_path, _lock: lock })
    }

    /// Takes the writer's lock, or says who holds it.
    fn lock(lock_path: &Path, target: &Path) -> Result<File> {
        let held = || Error::Data {
            file: target.display().to_string(),
            message: "another silentrun command is writing this folder (it holds the lock beside it); \
                      wait for it to finish, or choose another --out"
                .into(),
        };
        // Lock, then check the file is still the one at that path: a writer that
        // finished may have removed it between our open and our lock.
        for _ in 0..8 {
            let f = std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(lock_path)
                .map_err(|e| Error::io(lock_path, "create the output folder's lock", e))?;
            // An advisory lock (flock on Unix) through `fs4`: the kernel drops it when the
            // process dies, so a killed writer never leaves the folder locked.
            match fs4::fs_std::FileExt::try_lock_exclusive(&f) {
                Ok(true) => {}
                Ok(false) => return Err(held()),
                Err(e) => return Err(Error::io(lock_path, "lock the output folder", e)),
            }
            if same_file(&f, lock_path) {
                return Ok(f);
            }
        }
        Err(held())
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// The folder it will become.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The lock file beside the target (removed by [`StagedFolder::commit`]).
    pub fn lock_path(&self) -> &Path {
        &self.lock_path
    }

    /// Renames the staging folder into place, replacing the target whole.
    pub fn commit(self) -> Result<()> {
        let old = sibling(&self.target, "old")?;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "remove a replaced folder", e))?;
        }
        if self.target.exists() {
            std::fs::rename(&self.target, &old).map_err(|e| Error::io(&self.target, "move the old folder aside", e))?;
        }
        std::fs::rename(&self.stage, &self.target)
            .map_err(|e| Error::io(&self.target, "move the finished folder into place", e))?;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "remove the replaced folder", e))?;
        }
        // Still holding the lock: the next writer creates a fresh one.
        let _ = std::fs::remove_file(&self.lock_path);
        Ok(())
    }
}

#[cfg(unix)]
fn same_file(f: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (f.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Every file under `dir`, relative and `/`-separated, sorted; `skip` says
/// which relative paths (files or folders) to leave out.
pub fn list_files(dir: &Path, skip: &dyn Fn(&str) -> bool) -> Result<Vec<String>> {
    fn walk(root: &Path, rel: &str, skip: &dyn Fn(&str) -> bool, out: &mut Vec<String>) -> Result<()> {
        let here = if rel.is_empty() { root.to_path_buf() } else { root.join(rel) };
        let entries = std::fs::read_dir(&here).map_err(|e| Error::io(&here, "list the output folder", e))?;
        for entry in entries {
            let entry = entry.map_err(|e| Error::io(&here, "list the output folder", e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = if rel.is_empty() { name } else { format!("{rel}/{name}") };
            if skip(&path) {
                continue;
            }
            let kind = entry.file_type().map_err(|e| Error::io(entry.path(), "list the output folder", e))?;
            if kind.is_dir() {
                walk(root, &path, skip, out)?;
            } else {
                out.push(path);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, "", skip, &mut out)?;
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_folder() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        let first = StagedFolder::begin(&target, Existing::Refuse).unwrap();
        let err = StagedFolder::begin(&target, Existing::Replace).unwrap_err().to_string();
        assert!(err.contains("another silentrun command is writing"), "{err}");
        std::fs::write(first.path().join("a.txt"), b"a").unwrap();
        first.commit().unwrap();
        assert_eq!(std::fs::read(target.join("a.txt")).unwrap(), b"a");
        // Once committed, the lock is free again, and nothing is left beside the folder.
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out")]);
    }

    #[test]
    fn a_non_empty_target_is_refused_and_replacing_it_leaves_no_stale_file() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("stale.png"), b"old").unwrap();
        let err = StagedFolder::begin(&target, Existing::Refuse).unwrap_err().to_string();
        assert!(err.contains("--force"), "{err}");
        let s = StagedFolder::begin(&target, Existing::Replace).unwrap();
        std::fs::write(s.path().join("new.txt"), b"n").unwrap();
        // Until the commit the old folder is untouched.
        assert!(target.join("stale.png").is_file());
        s.commit().unwrap();
        assert!(!target.join("stale.png").exists());
        assert!(target.join("new.txt").is_file());
    }

    #[test]
    fn an_interrupted_stage_is_discarded_unless_resumed() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        let s = StagedFolder::begin(&target, Existing::Refuse).unwrap();
        std::fs::write(s.path().join("done-1.json"), b"1").unwrap();
        drop(s); // killed before the commit
        assert!(!target.exists());
        let r = StagedFolder::resume(&target, Existing::Refuse).unwrap();
        assert!(r.path().join("done-1.json").is_file());
        drop(r);
        let b = StagedFolder::begin(&target, Existing::Refuse).unwrap();
        assert!(!b.path().join("done-1.json").exists());
    }

    #[test]
    fn the_manifest_catches_truncation_missing_files_and_the_wrong_kind() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir_all(d.join("sub")).unwrap();
        std::fs::write(d.join("a.csv"), b"1,2,3\n4,5,6\n").unwrap();
        std::fs::write(d.join("sub/b.toml"), b"x = 1\n").unwrap();
        let err = check_manifest(d, "run").unwrap_err().to_string();
        assert!(err.contains("no manifest.json"), "{err}");
        let files = list_files(d, &|_| false).unwrap();
        assert_eq!(files, ["a.csv", "sub/b.toml"]);
        write_manifest(d, "run", &files).unwrap();
        check_manifest(d, "run").unwrap();
        let err = check_manifest(d, "compare").unwrap_err().to_string();
        assert!(err.contains("not a `silentrun compare` one"), "{err}");
        // A manifest of an earlier version (lengths only) is refused with what to do.
        let text = std::fs::read_to_string(d.join(MANIFEST)).unwrap();
        let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
        for f in old["files"].as_array_mut().unwrap() {
            f.as_object_mut().unwrap().remove("sha256");
        }
        std::fs::write(d.join(MANIFEST), serde_json::to_string_pretty(&old).unwrap()).unwrap();
        let err = check_manifest(d, "run").unwrap_err().to_string();
        assert!(
            err.contains("written by an earlier silentrun") && err.contains("`silentrun run` command again"),
            "{err}"
        );
        std::fs::write(d.join(MANIFEST), text).unwrap();
        check_manifest(d, "run").unwrap();
        // The same length, other bytes (an edit, or blocks that never reached the disk).
        std::fs::write(d.join("a.csv"), b"1,2,3\n4,5,7\n").unwrap();
        let err = check_manifest(d, "run").unwrap_err().to_string();
        assert!(err.contains("a.csv does not have the SHA-256 its manifest lists"), "{err}");
        std::fs::write(d.join("a.csv"), b"\0\0\0\0\0\0\0\0\0\0\0\0").unwrap();
        assert!(check_manifest(d, "run").unwrap_err().to_string().contains("SHA-256"));
        std::fs::write(d.join("a.csv"), b"1,2,3\n").unwrap();
        let err = check_manifest(d, "run").unwrap_err().to_string();
        assert!(err.contains("a.csv is 6 bytes, its manifest says 12"), "{err}");
        std::fs::remove_file(d.join("sub/b.toml")).unwrap();
        write_manifest(d, "run", &["a.csv".to_string()]).unwrap();
        check_manifest(d, "run").unwrap();
    }
}
