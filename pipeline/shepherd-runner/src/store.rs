//! The artifact store: `<artifacts>/<experiment>/<stage>/<cell>/` holds a cell's resolved
//! `config.toml`, its outputs and its `manifest.json`. A cell is computed in
//! `<experiment>/.partial/<stage>/<cell>/`, every file written to a temporary name and
//! renamed, the manifest last, and the directory renamed into place: a crash at any
//! moment leaves either the old complete cell, nothing, or a partial directory that the
//! next run removes.

use crate::hash::sha256_file;
use crate::manifest::{self, FileEntry, Manifest};
use crate::plan::CellPlan;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The resolved config's file name.
pub const CONFIG: &str = "config.toml";

/// One experiment's directory.
#[derive(Debug, Clone)]
pub struct Store {
    /// `<artifacts>/<experiment>`.
    pub root: PathBuf,
}

/// What is on disk for a cell.
#[derive(Debug, Clone, PartialEq)]
pub enum CellState {
    /// Complete and verified.
    Complete(Box<Manifest>),
    /// Nothing there.
    Missing,
    /// Complete, but for another configuration.
    Stale(String),
    /// Incomplete, unreadable or failing its checksums.
    Corrupt(String),
}

impl Store {
    /// The store of `experiment` under `artifacts`.
    pub fn new(artifacts: &Path, experiment: &str) -> Self {
        Store {
            root: artifacts.join(experiment),
        }
    }

    /// A cell's directory.
    pub fn cell_dir(&self, cell: &CellPlan) -> PathBuf {
        self.root.join(&cell.stage).join(&cell.rel)
    }

    /// The directory a cell is computed in.
    pub fn partial_dir(&self, cell: &CellPlan) -> PathBuf {
        self.root.join(".partial").join(&cell.stage).join(&cell.rel)
    }

    /// Reads and verifies what is on disk for `cell`. A stale cell made by other code
    /// versions says which.
    pub fn check(&self, cell: &CellPlan) -> CellState {
        let dir = self.cell_dir(cell);
        match check_dir(&dir, &cell.config_hash) {
            CellState::Stale(why) => {
                let old = std::fs::read_to_string(dir.join(CONFIG)).unwrap_or_default();
                CellState::Stale(code_changes(&old, &cell.config_text).unwrap_or(why))
            }
            state => state,
        }
    }

    /// [`Store::check`] without reading the outputs' bytes: the manifest, the config hash
    /// and every file's presence and size ([`Depth::Sizes`], for `status`).
    pub fn check_sizes(&self, cell: &CellPlan) -> CellState {
        check_dir_to(&self.cell_dir(cell), &cell.config_hash, Depth::Sizes)
    }

    /// Reads a complete cell's manifest.
    pub fn manifest(&self, cell: &CellPlan) -> anyhow::Result<Manifest> {
        read_manifest(&self.cell_dir(cell))
    }

    /// A fresh, empty partial directory for `cell` (removing any left by a crash).
    pub fn begin(&self, cell: &CellPlan) -> std::io::Result<PathBuf> {
        let dir = self.partial_dir(cell);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
        std::fs::create_dir_all(&dir)?;
        shepherd_files::write_bytes(&dir.join(CONFIG), cell.config_text.as_bytes())?;
        Ok(dir)
    }

    /// Checksums the partial directory's files, writes the manifest built by `manifest`
    /// from them, and moves the directory into place.
    pub fn commit(
        &self,
        cell: &CellPlan,
        partial: &Path,
        manifest: impl FnOnce(BTreeMap<String, FileEntry>) -> Manifest,
    ) -> anyhow::Result<Manifest> {
        let files = checksum_files(partial)?;
        let manifest = manifest(files);
        let json = serde_json::to_vec_pretty(&manifest)?;
        shepherd_files::write_bytes(&partial.join(manifest::FILE), &json)?;
        let target = self.cell_dir(cell);
        if target.exists() {
            std::fs::remove_dir_all(&target)?;
        }
        std::fs::create_dir_all(target.parent().expect("a cell has a stage directory"))?;
        std::fs::rename(partial, &target)?;
        Ok(manifest)
    }
}

/// The `[code]` versions that differ between two resolved configs, as a reason to
/// recompute (`None` when they agree, so something else changed).
fn code_changes(old: &str, new: &str) -> Option<String> {
    let code = |text: &str| -> BTreeMap<String, String> {
        toml::from_str::<toml::Table>(text)
            .ok()
            .and_then(|t| t.get("code").and_then(|c| c.as_table()).cloned())
            .map(|c| c.iter().map(|(k, v)| (k.clone(), v.to_string())).collect())
            .unwrap_or_default()
    };
    let (old, new) = (code(old), code(new));
    let changed: Vec<String> = old
        .keys()
        .chain(new.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|k| old.get(*k) != new.get(*k))
        .map(|k| {
            let shown = |v: Option<&String>| v.map_or("none", String::as_str).to_string();
            format!("{k} {} → {}", shown(old.get(k)), shown(new.get(k)))
        })
        .collect();
    (!changed.is_empty()).then(|| format!("made by other code (version {})", changed.join(", ")))
}

/// How closely a cell's files are checked against its manifest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// Every file's size and SHA-256 (`run`, `verify`, a task's inputs).
    Checksums,
    /// Every file's presence and size only (`status`: linear in the manifests and
    /// directory entries it reads, never in the bytes of the outputs).
    Sizes,
}

/// Size and SHA-256 of every file in `dir` except the manifest; a subdirectory or a
/// leftover temporary file is an error.
fn checksum_files(dir: &Path) -> anyhow::Result<BTreeMap<String, FileEntry>> {
    list_files(dir, Depth::Checksums)
}

/// As [`checksum_files`] to `depth`: under [`Depth::Sizes`] the SHA-256 is left empty.
fn list_files(dir: &Path, depth: Depth) -> anyhow::Result<BTreeMap<String, FileEntry>> {
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == manifest::FILE {
            continue;
        }
        anyhow::ensure!(
            entry.file_type()?.is_file() && !name.ends_with(".tmp"),
            "unexpected entry {name:?} in {}",
            dir.display()
        );
        let (sha256, bytes) = match depth {
            Depth::Checksums => sha256_file(&entry.path())?,
            Depth::Sizes => (String::new(), entry.metadata()?.len()),
        };
        files.insert(name, FileEntry { bytes, sha256 });
    }
    Ok(files)
}

/// Before a recording is decoded (`shepherd view`): where `target` is a cell directory, or a
/// file in one, whose manifest lists the cell's `trajectories.mcap`, that file must have the
/// listed SHA-256 (a damaged file is refused, never handed to the decoder). Targets outside a
/// cell are left to the decoder's own errors.
pub fn check_recording(target: &Path) -> Result<(), String> {
    let Some(dir) = (if target.is_dir() {
        Some(target)
    } else {
        target.parent()
    }) else {
        return Ok(());
    };
    let mcap = dir.join(shepherd_record::MCAP_FILE);
    if !dir.join(manifest::FILE).is_file() || !mcap.is_file() {
        return Ok(());
    }
    let m = read_manifest(dir).map_err(|e| format!("{e:#}"))?;
    let Some(entry) = m.files.get(shepherd_record::MCAP_FILE) else {
        return Ok(());
    };
    let (sha256, _) = sha256_file(&mcap).map_err(|e| format!("{}: {e}", mcap.display()))?;
    if sha256 == entry.sha256 {
        Ok(())
    } else {
        Err(format!(
            "{} differs from its manifest's checksum: the recording is damaged (`shepherd verify` \
             names every such cell; `shepherd run` recomputes it)",
            mcap.display()
        ))
    }
}

/// Reads a cell directory's manifest.
pub fn read_manifest(dir: &Path) -> anyhow::Result<Manifest> {
    let path = dir.join(manifest::FILE);
    let bytes = std::fs::read(&path)?;
    let m: Manifest = serde_json::from_slice(&bytes)
        .map_err(|e| anyhow::anyhow!("{} is unreadable: {e}", path.display()))?;
    anyhow::ensure!(
        m.format == manifest::FORMAT,
        "{} has format {}, this runner reads {}",
        path.display(),
        m.format,
        manifest::FORMAT
    );
    Ok(m)
}

/// Verifies a cell directory against the config hash it should have.
pub fn check_dir(dir: &Path, config_hash: &str) -> CellState {
    check_dir_to(dir, config_hash, Depth::Checksums)
}

/// [`check_dir`] to `depth`.
pub fn check_dir_to(dir: &Path, config_hash: &str, depth: Depth) -> CellState {
    // A cell's directory and files are the store's own: a symbolic link (to anywhere,
    // inside the store or out of it) is never read as a cell. Its files are listed from
    // the directory, never taken from the manifest's names, so a manifest naming
    // `../x` or `/etc/x` only makes its cell corrupt (the name is "missing").
    let linked = |p: &Path| std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink());
    if linked(dir) || linked(&dir.join(manifest::FILE)) {
        return CellState::Corrupt(
            "a symbolic link where the store keeps its own directory or manifest".into(),
        );
    }
    if !dir.exists() {
        return CellState::Missing;
    }
    if !dir.join(manifest::FILE).exists() {
        return CellState::Corrupt("incomplete: no manifest.json".into());
    }
    let m = match read_manifest(dir) {
        Ok(m) => m,
        Err(e) => return CellState::Corrupt(e.to_string()),
    };
    let found = match list_files(dir, depth) {
        Ok(f) => f,
        Err(e) => return CellState::Corrupt(e.to_string()),
    };
    for (name, want) in &m.files {
        match found.get(name) {
            None => return CellState::Corrupt(format!("{name} is missing")),
            Some(got) if depth == Depth::Sizes && got.bytes != want.bytes => {
                return CellState::Corrupt(format!(
                    "{name} has {} bytes, the manifest says {}",
                    got.bytes, want.bytes
                ))
            }
            Some(_) if depth == Depth::Sizes => {}
            Some(got) if got != want => {
                return CellState::Corrupt(format!(
                    "{name} fails its checksum: manifest says {} bytes, sha256 {}; found {} bytes, sha256 {}",
                    want.bytes, want.sha256, got.bytes, got.sha256
                ))
            }
            Some(_) => {}
        }
    }
    if let Some(extra) = found.keys().find(|n| !m.files.contains_key(*n)) {
        return CellState::Corrupt(format!("{extra} is not in the manifest"));
    }
    if m.files.get(CONFIG).map(|f| f.sha256.as_str()) != Some(m.config_hash.as_str()) {
        return CellState::Corrupt("config.toml does not match the manifest's config hash".into());
    }
    if m.config_hash != config_hash {
        // The first 12 characters, or the whole when shorter (or not cut at a character).
        let short = |h: &str| h.get(..12).unwrap_or(h).to_string();
        return CellState::Stale(format!(
            "config changed (hash {} → {})",
            short(&m.config_hash),
            short(config_hash)
        ));
    }
    CellState::Complete(Box::new(m))
}
