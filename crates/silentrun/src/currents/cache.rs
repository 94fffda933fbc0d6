//! The prepared current model on disk, reused across processes.
//!
//! Preparing currents from data files (reading two dozen NetCDF files and
//! resampling them onto S for `model = "grid"`, fitting the network for
//! `model = "network"`) costs more than a default run's simulation, and
//! every process did it again. An entry holds what preparing gave — the
//! grid field's nodes and slices, or the fitted network with its time
//! origin — and the notes printed about it, keyed by a SHA-256 of
//! everything the preparation reads: the bytes of every data file (the
//! built-in ones included), the `[currents]` settings, S and its place on the
//! Earth, the run's time window, silentrun's version and the source of the
//! code that prepares (so a changed build never reads an older build's
//! entry). A hit gives the
//! same field, bit for bit, as preparing again (floats are stored as their
//! bits), so outputs do not depend on the cache.
//!
//! **Where** ([`CurrentCache::from_env`]): `$SILENTRUN_CACHE_DIR`, else
//! `$XDG_CACHE_HOME/silentrun`, else `$HOME/.cache/silentrun`; none when
//! `SILENTRUN_NO_CACHE` is set (to anything but `0` or empty) or no
//! location is known. The library prepares afresh unless a front end sets
//! the process's cache ([`CurrentCache::set_process`]); the CLI does, and
//! `--no-cache` turns it off for one command.
//!
//! **Never an error, never a wrong result**: an entry is written to a
//! temporary name and renamed into place; reading checks its magic, format,
//! stored key and a SHA-256 of its contents, and an entry that fails any
//! check (truncated, corrupt, of another version) is prepared again and
//! replaced. A location that cannot be created or written (read-only home)
//! means no cache, silently.

use super::build::{BuiltCurrent, region_frame};
use super::network_field::{NetworkField, NetworkModel};
use super::{BUILTIN_PREFIX, CurrentField, CurrentsSpec, Domain, GridField};
use crate::geometry::{Lattice, Vec2};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

/// The variable naming the cache folder.
pub const CACHE_DIR_ENV: &str = "SILENTRUN_CACHE_DIR";
/// The variable that turns the cache off (any value but empty or `0`).
pub const NO_CACHE_ENV: &str = "SILENTRUN_NO_CACHE";

/// First bytes of every entry.
const MAGIC: &[u8; 16] = b"silentrun-cache\n";
/// Layout of an entry; entries of another layout are prepared again.
const FORMAT: u32 = 1;
/// Bytes of a SHA-256.
const DIGEST: usize = 32;

/// `(name, bytes)` of source files, read at compile time.
macro_rules! sources {
    ($($file:literal),* $(,)?) => { &[$(($file, include_bytes!($file) as &[u8])),*] };
}

/// The source of everything that prepares a current model (this folder, the
/// frames, the grid type), in every key: while silentrun is developed its
/// version does not move, and an entry made by other code must never be
/// read back as this code's result. (A test checks that no file of the
/// folder is left out.)
const PREPARING_CODE: &[(&str, &[u8])] = sources!(
    "build.rs",
    "builtin.rs",
    "cache.rs",
    "codar.rs",
    "csv_samples.rs",
    "double_gyre.rs",
    "fit.rs",
    "grid_field.rs",
    "gridded.rs",
    "mlp.rs",
    "mod.rs",
    "netcdf.rs",
    "network_field.rs",
    "samples.rs",
    "settings.rs",
    "skill.rs",
    "test_cdf1.rs",
    "trainbr.rs",
    "../frames.rs",
    "../geometry/grid.rs",
);

/// Where prepared current models are kept (or nowhere).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CurrentCache {
    dir: Option<PathBuf>,
}

/// The process's cache, off until a front end sets it.
static PROCESS: RwLock<CurrentCache> = RwLock::new(CurrentCache { dir: None });

/// The digest naming one preparation (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CacheKey([u8; DIGEST]);

impl CacheKey {
    /// Lowercase hex, as `sha256sum` prints it.
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// What a preparation gave that can be stored: the field's data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) enum Prepared {
    /// A [`GridField`]: the lattice and slice times here, u then v (each
    /// slice after slice) as little-endian f64 after the header.
    Grid {
        /// Node (0, 0), m.
        origin_m: [f64; 2],
        /// Spacing along x and y, m.
        spacing_m: [f64; 2],
        /// Nodes along x and y.
        nodes: [usize; 2],
        /// Slice times, simulation s.
        times_s: Vec<f64>,
    },
    /// A fitted network and the Unix time of simulation time 0.
    Network {
        /// The network (boxed: far larger than a grid's header).
        model: Box<NetworkModel>,
        /// Simulation time t is the network's data time `t0_unix_s + t`.
        t0_unix_s: f64,
    },
}

/// The header of an entry (JSON: serde_json writes and reads floats exactly).
#[derive(Serialize, Deserialize)]
struct Header {
    notes: Vec<String>,
    prepared: Prepared,
}

impl CurrentCache {
    /// No cache: every preparation is done afresh.
    pub fn off() -> Self {
        Self { dir: None }
    }

    /// Entries in `dir` (created when first written).
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        Self { dir: Some(dir.into()) }
    }

    /// The documented location: `$SILENTRUN_CACHE_DIR`, else
    /// `$XDG_CACHE_HOME/silentrun`, else `$HOME/.cache/silentrun`; off when
    /// `$SILENTRUN_NO_CACHE` is set (not empty, not `0`) or none is known.
    pub fn from_env() -> Self {
        let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
        if var(NO_CACHE_ENV).is_some_and(|v| v != "0") {
            return Self::off();
        }
        let dir = var(CACHE_DIR_ENV)
            .map(PathBuf::from)
            .or_else(|| var("XDG_CACHE_HOME").map(|d| PathBuf::from(d).join("silentrun")))
            .or_else(|| var("HOME").map(|d| PathBuf::from(d).join(".cache").join("silentrun")));
        Self { dir }
    }

    /// The cache [`super::build::build_current`] uses in this process (off
    /// unless [`Self::set_process`] was called).
    pub fn process() -> Self {
        PROCESS.read().map(|c| c.clone()).unwrap_or_default()
    }

    /// Sets the process's cache (a front end's choice: the library alone never writes outside its outputs).
    pub fn set_process(cache: Self) {
        if let Ok(mut c) = PROCESS.write() {
            *c = cache;
        }
    }

    /// The folder, when there is a cache.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The key of preparing `settings` over `domain`, or None when nothing is
    /// worth keeping (no data files, a `network_file` read as it is) or a data
    /// file cannot be read (preparing then reports it).
    pub fn key(settings: &CurrentsSpec, domain: &Domain) -> Option<CacheKey> {
        let CurrentsSpec::File { paths, network_file: None, .. } = settings else {
            return None;
        };
        let mut h = Sha256::new();
        let mut field = |bytes: &[u8]| {
            // Each field with its length, so that no two inputs hash the same bytes.
            h.update((bytes.len() as u64).to_le_bytes());
            h.update(bytes);
        };
        field(b"silentrun current model");
        field(env!("CARGO_PKG_VERSION").as_bytes());
        field(&FORMAT.to_le_bytes());
        for (name, code) in PREPARING_CODE {
            field(name.as_bytes());
            field(code);
        }
        // Every setting, not only those known to matter: a new one cannot be forgotten.
        field(serde_json::to_string(settings).ok()?.as_bytes());
        let r = domain.region;
        let centre = domain.centre.map_or([f64::NAN; 2], |c| [c.lat_deg, c.lon_deg]);
        for x in [r.width, r.height, centre[0], centre[1], domain.start_s, domain.end_s] {
            field(&x.to_bits().to_le_bytes());
        }
        for p in super::builtin::expand(paths) {
            field(p.as_bytes());
            match p.strip_prefix(BUILTIN_PREFIX) {
                Some(name) => field(super::builtin::file(name)?),
                None => field(&std::fs::read(&p).ok()?),
            }
        }
        Some(CacheKey(h.finalize().into()))
    }

    /// The entry file of `key`.
    pub fn entry_path(&self, key: &CacheKey) -> Option<PathBuf> {
        self.dir.as_ref().map(|d| d.join(format!("currents-{}.bin", key.hex())))
    }

    /// The stored preparation of `key` over `domain`, or None (no cache, no
    /// entry, or an entry that fails a check).
    pub fn load(&self, key: &CacheKey, domain: &Domain) -> Option<BuiltCurrent> {
        let bytes = std::fs::read(self.entry_path(key)?).ok()?;
        let (header, values) = decode(&bytes, key)?;
        let Header { notes, prepared } = header;
        let (field, network): (Arc<dyn CurrentField>, _) = match prepared {
            Prepared::Grid { origin_m, spacing_m, nodes, times_s } => {
                let lattice = Lattice::with_spacing(
                    nodes[0],
                    nodes[1],
                    Vec2::new(origin_m[0], origin_m[1]),
                    spacing_m[0],
                    spacing_m[1],
                );
                if values.len() % 2 != 0 {
                    return None;
                }
                let (u, v) = values.split_at(values.len() / 2);
                (Arc::new(GridField::from_parts(lattice, times_s, u, v)?), None)
            }
            Prepared::Network { model, t0_unix_s } => {
                let (frame, region, _) = region_frame(domain)?;
                (Arc::new(NetworkField::new((*model).clone(), &frame, region, t0_unix_s)), Some(*model))
            }
        };
        Some(BuiltCurrent { field, notes, network })
    }

    /// Keeps `built` (prepared as `prepared`) under `key`; quietly nothing
    /// when there is no cache or it cannot be written.
    pub(crate) fn store(&self, key: &CacheKey, built: &BuiltCurrent, prepared: Prepared) {
        let (Some(dir), Some(path)) = (self.dir.as_ref(), self.entry_path(key)) else {
            return;
        };
        let values: Vec<f64> = match (&prepared, built.field.model()) {
            (Prepared::Grid { .. }, super::CurrentModel::Grid { u_mps, v_mps, .. }) => {
                u_mps.into_iter().chain(v_mps).collect()
            }
            (Prepared::Grid { .. }, _) => return,
            (Prepared::Network { .. }, _) => Vec::new(),
        };
        let header = Header { notes: built.notes.clone(), prepared };
        let Some(bytes) = encode(&header, &values, key) else {
            return;
        };
        // Best effort: a cache that cannot be written is no cache.
        let _ = write_entry(dir, &path, &bytes);
    }
}

/// An entry: magic, format, key, header length and JSON, value count and
/// little-endian f64 values, then a SHA-256 of all that.
fn encode(header: &Header, values: &[f64], key: &CacheKey) -> Option<Vec<u8>> {
    let json = serde_json::to_vec(header).ok()?;
    let mut out = Vec::with_capacity(MAGIC.len() + 4 + DIGEST + 16 + json.len() + 8 * values.len() + DIGEST);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&key.0);
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(values.len() as u64).to_le_bytes());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let sum = Sha256::digest(&out);
    out.extend_from_slice(&sum);
    Some(out)
}

/// The header and values of an entry written by [`encode`] for `key`; None
/// on any mismatch (magic, format, key, checksum, sizes, JSON).
fn decode(bytes: &[u8], key: &CacheKey) -> Option<(Header, Vec<f64>)> {
    let body_len = bytes.len().checked_sub(DIGEST)?;
    let (body, sum) = bytes.split_at(body_len);
    if Sha256::digest(body).as_slice() != sum {
        return None;
    }
    let mut rest = body;
    let mut take = |n: usize| -> Option<&[u8]> {
        let (a, b) = rest.split_at_checked(n)?;
        rest = b;
        Some(a)
    };
    if take(MAGIC.len())? != MAGIC || take(4)? != FORMAT.to_le_bytes() || take(DIGEST)? != key.0 {
        return None;
    }
    let len = |b: &[u8]| usize::try_from(u64::from_le_bytes(b.try_into().ok()?)).ok();
    let json_len = len(take(8)?)?;
    let header: Header = serde_json::from_slice(take(json_len)?).ok()?;
    let count = len(take(8)?)?;
    let raw = take(count.checked_mul(8)?)?;
    if !rest.is_empty() {
        return None;
    }
    let values = raw.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default())).collect();
    Some((header, values))
}

/// Writes `bytes` to `path` in `dir` through a temporary name and a rename,
/// so that a reader sees a whole entry or none. Not synced to disk: an entry
/// lost or torn by a crash fails its checksum and is prepared again.
fn write_entry(dir: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
    let result =
        std::fs::File::create(&tmp).and_then(|mut f| f.write_all(bytes)).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    /// Every source file of the currents folder is in the key's code.
    #[test]
    fn every_source_of_the_currents_is_in_the_key() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join("currents");
        let mut on_disk: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".rs"))
            .collect();
        on_disk.sort();
        let mut listed: Vec<&str> =
            super::PREPARING_CODE.iter().map(|(n, _)| *n).filter(|n| !n.starts_with("../")).collect();
        listed.sort();
        assert_eq!(listed, on_disk);
    }

    use super::*;
    use crate::currents::CurrentModelKind;
    use crate::currents::build::build_current_in;
    use crate::scenario::ScenarioSpec;

    fn build(spec: &ScenarioSpec, cache: &CurrentCache) -> BuiltCurrent {
        build_current_in(&spec.currents, &spec.current_domain(), "default", &mut |_| {}, cache).unwrap()
    }

    /// What a field is, as plain data and at a few points (the network's model has no grid to compare).
    fn fingerprint(b: &BuiltCurrent) -> (String, Vec<[u64; 2]>) {
        let points = (0..50).map(|k| {
            let v = b.field.velocity(Vec2::new(1800.0 * k as f64, 1650.0 * k as f64), 440.0 * k as f64);
            [v.x.to_bits(), v.y.to_bits()]
        });
        (serde_json::to_string(&b.field.model()).unwrap(), points.collect())
    }

    #[test]
    fn a_warm_entry_gives_the_fresh_field_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let cache = CurrentCache::at(dir.path().join("cache"));
        let spec = ScenarioSpec::paper_default();
        let fresh = build(&spec, &CurrentCache::off());
        let cold = build(&spec, &cache);
        let key = CurrentCache::key(&spec.currents, &spec.current_domain()).unwrap();
        assert!(cache.entry_path(&key).unwrap().is_file());
        let warm = cache.load(&key, &spec.current_domain()).expect("the entry just written");
        for b in [&cold, &warm] {
            assert_eq!(fingerprint(b), fingerprint(&fresh));
            assert_eq!(b.notes, fresh.notes);
        }
    }

    #[test]
    fn a_fitted_network_is_kept_too() {
        let dir = tempfile::tempdir().unwrap();
        let cache = CurrentCache::at(dir.path());
        let mut spec = ScenarioSpec::paper_default();
        if let CurrentsSpec::File { model, hidden, .. } = &mut spec.currents {
            *model = CurrentModelKind::Network;
            *hidden = 3; // a small fit: the test is about keeping it, not about its skill
        }
        let fresh = build(&spec, &cache);
        let key = CurrentCache::key(&spec.currents, &spec.current_domain()).unwrap();
        let warm = cache.load(&key, &spec.current_domain()).expect("the entry just written");
        assert_eq!(fingerprint(&warm), fingerprint(&fresh));
        assert_eq!(warm.network, fresh.network);
        assert_eq!(warm.notes, fresh.notes);
    }

    #[test]
    fn a_damaged_or_foreign_entry_is_prepared_again() {
        let dir = tempfile::tempdir().unwrap();
        let cache = CurrentCache::at(dir.path());
        let spec = ScenarioSpec::paper_default();
        let fresh = build(&spec, &CurrentCache::off());
        let key = CurrentCache::key(&spec.currents, &spec.current_domain()).unwrap();
        let path = cache.entry_path(&key).unwrap();
        build(&spec, &cache);
        let good = std::fs::read(&path).unwrap();
        let mut flipped = good.clone();
        flipped[good.len() / 2] ^= 1;
        let mut other_key = good.clone();
        other_key[MAGIC.len() + 4] ^= 1;
        let mut other_format = good.clone();
        other_format[MAGIC.len()] ^= 1;
        for damaged in [good[..good.len() / 3].to_vec(), flipped, other_key, other_format, Vec::new(), b"junk".to_vec()]
        {
            std::fs::write(&path, &damaged).unwrap();
            assert!(cache.load(&key, &spec.current_domain()).is_none());
            assert_eq!(fingerprint(&build(&spec, &cache)), fingerprint(&fresh));
            assert_eq!(std::fs::read(&path).unwrap(), good, "the entry is rewritten whole");
        }
    }

    #[test]
    fn every_input_changes_the_key() {
        let spec = ScenarioSpec::paper_default();
        let key = |s: &ScenarioSpec| CurrentCache::key(&s.currents, &s.current_domain()).unwrap();
        let base = key(&spec);
        let mut spacing = spec.clone();
        if let CurrentsSpec::File { grid_spacing_m, .. } = &mut spacing.currents {
            *grid_spacing_m = 1500.0;
        }
        let mut window = spec.clone();
        window.time.end_s -= 600.0;
        let mut place = spec.clone();
        place.region.centre_lat_deg = place.region.centre_lat_deg.map(|l| l + 0.01);
        let mut model = spec.clone();
        if let CurrentsSpec::File { model, .. } = &mut model.currents {
            *model = CurrentModelKind::Network;
        }
        for other in [spacing, window, place, model] {
            assert_ne!(key(&other), base);
        }
        assert_eq!(key(&spec.clone()), base);
    }

    #[test]
    fn an_unwritable_location_is_no_cache() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a-file");
        std::fs::write(&file, b"not a folder").unwrap();
        let cache = CurrentCache::at(file.join("cache")); // cannot be created under a file
        let spec = ScenarioSpec::paper_default();
        assert_eq!(fingerprint(&build(&spec, &cache)), fingerprint(&build(&spec, &CurrentCache::off())));
    }

    #[test]
    fn fields_without_data_files_are_not_kept() {
        let domain = ScenarioSpec::paper_default().current_domain();
        assert!(CurrentCache::key(&CurrentsSpec::None, &domain).is_none());
        let gyre = CurrentsSpec::DoubleGyre { peak_speed_mps: 0.3, epsilon: 0.1, period_s: 3600.0 };
        assert!(CurrentCache::key(&gyre, &domain).is_none());
    }
}
