//! A plan written once into the store and read back a cell at a time, so that a
//! `--cell-index` task of a large sweep starts in time that grows with its own inputs, not
//! with the experiment: planning 40,000 cells costs a task about 0.4 s, reading its cell
//! from the index a few milliseconds.
//!
//! `<store>/.plan/<key>/` holds `header.json` (per stage: its first cell, its count and the
//! config tails its cells share), `cells.jsonl` (one record per cell, in plan order: the
//! cell's own fields and the start of its `config.toml`) and `cells.offsets` (the byte offset
//! of every record and of the end, little-endian u64). The key is the SHA-256 of the spec's
//! text and of the running binary's identity (version, revision, size and modification
//! time: [`crate::provenance::binary_identity`], which a Slurm task's staged copy of the
//! submitting binary shares), so an edited spec or a rebuilt binary never reads an index
//! planned by another.
//!
//! Any full plan of a run or a Slurm submission writes the index when it is absent; a task
//! that finds no usable index (missing, of another key, damaged in any way) plans the
//! whole experiment as before. A record is checked against the config hash it carries.

use crate::error::SpecError;
use crate::hash::sha256_hex;
use crate::plan::{build, CellPlan, ConfigTail, Plan};
use crate::source::SpecSource;
use crate::spec::{Condition, ExperimentSpec};
use crate::store::Store;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The index directory inside an experiment's store.
const DIR: &str = ".plan";
/// The layout's version: an index of another is not read.
const FORMAT: u32 = 2;

#[derive(Serialize, Deserialize)]
struct Header {
    format: u32,
    key: String,
    stages: Vec<StageHeader>,
}

#[derive(Serialize, Deserialize)]
struct StageHeader {
    name: String,
    /// The plan-order index of its first cell.
    first: usize,
    count: usize,
    tails: Vec<ConfigTail>,
}

#[derive(Serialize, Deserialize)]
struct CellRecord {
    id: String,
    rel: String,
    seed: u64,
    condition: Option<Condition>,
    replicate: Option<u64>,
    axes: Vec<(String, String)>,
    each_input: Option<String>,
    /// The index of the `each` input's cell in its stage.
    each_index: Option<usize>,
    /// `config_text` without its tail.
    prefix: String,
    tail: usize,
    config_hash: String,
}

/// The index key of a spec's text planned by this binary.
pub fn key(spec_text: &str) -> String {
    let exe = std::env::current_exe()
        .and_then(|exe| crate::provenance::binary_identity(&exe))
        .unwrap_or_default();
    let identity = format!(
        "{} {} {exe}",
        env!("CARGO_PKG_VERSION"),
        env!("SHEPHERD_BUILD_DIRTY"),
    );
    sha256_hex(format!("{}\0{identity}\0{spec_text}", FORMAT).as_bytes())
}

fn dir_of(store: &Store, key: &str) -> PathBuf {
    store.root.join(DIR).join(&key[..16])
}

/// Writes `plan`'s index under `key` unless it is there; removes the indexes of other keys.
/// Best effort: an index that cannot be written only means tasks plan in full.
pub fn ensure(store: &Store, key: &str, plan: &Plan) {
    let dir = dir_of(store, key);
    if read_header(&dir, key).is_some() {
        return;
    }
    let parent = store.root.join(DIR);
    let temporary = parent.join(format!(".writing-{}", std::process::id()));
    let written = std::fs::create_dir_all(&temporary)
        .map_err(|e| e.to_string())
        .and_then(|()| write_files(&temporary, key, plan));
    let placed = written.and_then(|()| {
        if let Ok(entries) = std::fs::read_dir(&parent) {
            for entry in entries.flatten() {
                let name = entry.file_name();
                if !name.to_string_lossy().starts_with('.') {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
        }
        std::fs::rename(&temporary, &dir).map_err(|e| e.to_string())
    });
    if placed.is_err() {
        let _ = std::fs::remove_dir_all(&temporary);
    }
}

fn write_files(dir: &Path, key: &str, plan: &Plan) -> Result<(), String> {
    let mut cells = Vec::new();
    let mut offsets: Vec<u8> = Vec::new();
    let mut stages = Vec::new();
    let mut first = 0;
    for stage in &plan.stages {
        for cell in &stage.cells {
            let tail = &stage.tails[cell.tail].text;
            let prefix = cell
                .config_text
                .strip_suffix(tail.as_str())
                .ok_or_else(|| format!("cell {} does not end with its tail", cell.id))?;
            let each_index = cell
                .each_input
                .as_deref()
                .and_then(|id| plan.cell_position(id))
                .map(|(_, index)| index);
            let record = CellRecord {
                id: cell.id.clone(),
                rel: cell.rel.clone(),
                seed: cell.seed,
                condition: cell.condition,
                replicate: cell.replicate,
                axes: cell.axes.clone(),
                each_input: cell.each_input.clone(),
                each_index,
                prefix: prefix.to_string(),
                tail: cell.tail,
                config_hash: cell.config_hash.clone(),
            };
            offsets.extend_from_slice(&(cells.len() as u64).to_le_bytes());
            serde_json::to_writer(&mut cells, &record).map_err(|e| e.to_string())?;
            cells.push(b'\n');
        }
        stages.push(StageHeader {
            name: stage.name.clone(),
            first,
            count: stage.cells.len(),
            tails: stage.tails.clone(),
        });
        first += stage.cells.len();
    }
    offsets.extend_from_slice(&(cells.len() as u64).to_le_bytes());
    let header = Header {
        format: FORMAT,
        key: key.to_string(),
        stages,
    };
    let header = serde_json::to_vec(&header).map_err(|e| e.to_string())?;
    for (name, bytes) in [
        ("cells.jsonl", &cells),
        ("cells.offsets", &offsets),
        ("header.json", &header),
    ] {
        std::fs::write(dir.join(name), bytes).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn read_header(dir: &Path, key: &str) -> Option<Header> {
    let text = std::fs::read(dir.join("header.json")).ok()?;
    let header: Header = serde_json::from_slice(&text).ok()?;
    (header.format == FORMAT && header.key == key).then_some(header)
}

/// An index's two cell files, opened once for every record a task reads.
struct IndexFiles {
    offsets: std::fs::File,
    cells: std::fs::File,
    /// The size of `cells.jsonl`: no record is read past it.
    size: u64,
}

impl IndexFiles {
    fn open(dir: &Path) -> Option<Self> {
        let cells = std::fs::File::open(dir.join("cells.jsonl")).ok()?;
        Some(IndexFiles {
            offsets: std::fs::File::open(dir.join("cells.offsets")).ok()?,
            size: cells.metadata().ok()?.len(),
            cells,
        })
    }

    /// The cell at plan-order position `at`, checked against its config hash, with the
    /// index of its `each` input's cell in that cell's stage.
    fn read_cell(&mut self, at: usize, stage: &StageHeader) -> Option<(CellPlan, Option<usize>)> {
        let mut bounds = [0u8; 16];
        self.offsets.seek(SeekFrom::Start(8 * at as u64)).ok()?;
        self.offsets.read_exact(&mut bounds).ok()?;
        let start = u64::from_le_bytes(bounds[..8].try_into().ok()?);
        let end = u64::from_le_bytes(bounds[8..].try_into().ok()?);
        if start >= end || end > self.size {
            return None;
        }
        let mut bytes = vec![0u8; usize::try_from(end - start).ok()?];
        self.cells.seek(SeekFrom::Start(start)).ok()?;
        self.cells.read_exact(&mut bytes).ok()?;
        let record: CellRecord = serde_json::from_slice(&bytes).ok()?;
        cell_of(record, stage)
    }
}

/// A record as the cell it stands for, with its `each` input's index, if it carries the
/// config hash of its text.
fn cell_of(record: CellRecord, stage: &StageHeader) -> Option<(CellPlan, Option<usize>)> {
    let tail = stage.tails.get(record.tail)?;
    let config_text = format!("{}{}", record.prefix, tail.text);
    let config_hash = sha256_hex(config_text.as_bytes());
    let stage_of = |id: &str| id.split('/').next().map(str::to_string);
    if config_hash != record.config_hash || stage_of(&record.id)? != stage.name {
        return None;
    }
    let cell = CellPlan {
        id: record.id,
        stage: stage.name.clone(),
        rel: record.rel,
        seed: record.seed,
        condition: record.condition,
        replicate: record.replicate,
        axes: record.axes,
        each_input: record.each_input,
        work: tail.work.clone(),
        config_text,
        config_hash,
        tail: record.tail,
    };
    Some((cell, record.each_index))
}

/// Whether stage `name` is upstream of another stage in `stages` (then every cell of it may
/// be named by that stage's cells' inputs).
fn is_upstream_of_another(
    spec: &ExperimentSpec,
    name: &str,
    stages: &HashMap<String, Needed>,
) -> bool {
    (spec.stages.iter())
        .filter(|s| s.name != name && stages.contains_key(&s.name))
        .any(|s| crate::dag::depends_on(s).iter().any(|d| d == name))
}

/// Which cells of a stage a task reads.
enum Needed {
    All,
    One(usize),
}

/// Why no task plan came from the index.
enum Unusable {
    Spec(SpecError),
    Index,
}

impl From<SpecError> for Unusable {
    fn from(e: SpecError) -> Self {
        Unusable::Spec(e)
    }
}

/// The plan a `--cell-index` task of cell `index` of `stage` needs, from the index under
/// `key`: its own cell (then at index 0 of its stage), every cell of the stages it takes
/// whole and the one cell of an `each` input; other stages planned without cells. `None`
/// when the index is missing, of another key or damaged, or names no such cell: plan in
/// full then.
pub fn task_plan(
    store: &Store,
    key: &str,
    source: &SpecSource,
    spec: &ExperimentSpec,
    stage: &str,
    index: usize,
) -> Result<Option<Plan>, SpecError> {
    let dir = dir_of(store, key);
    let Some(header) = read_header(&dir, key) else {
        return Ok(None);
    };
    let Some(target) = header.stages.iter().find(|s| s.name == stage) else {
        return Ok(None);
    };
    if index >= target.count {
        return Ok(None);
    }
    let Some(mut files) = IndexFiles::open(&dir) else {
        return Ok(None);
    };
    let Some((cell, each_index)) = files.read_cell(target.first + index, target) else {
        return Ok(None);
    };
    let Some(target_spec) = spec.stages.iter().find(|s| s.name == stage) else {
        return Ok(None);
    };
    let each_stage = cell
        .each_input
        .as_deref()
        .and_then(|id| id.split('/').next());
    // Every stage upstream of the task's, whole (a cell's recorded inputs may name any of
    // them: a mode evaluation finds its push policy through its training cell's), but the
    // stage of an `each` input the task takes alone: only its one cell.
    let mut needed: HashMap<String, Needed> = HashMap::new();
    let mut pending: Vec<String> = crate::dag::depends_on(target_spec);
    while let Some(upstream) = pending.pop() {
        if needed.contains_key(&upstream) {
            continue;
        }
        needed.insert(upstream.clone(), Needed::All);
        if let Some(spec_of) = spec.stages.iter().find(|s| s.name == upstream) {
            pending.extend(crate::dag::depends_on(spec_of));
        }
    }
    for upstream in crate::dag::depends_on(target_spec) {
        let rules: Vec<_> = (target_spec.inputs.iter())
            .filter(|r| r.from == upstream)
            .collect();
        let alone = !rules.is_empty()
            && rules.iter().all(|r| r.each)
            && each_stage == Some(upstream.as_str())
            && !is_upstream_of_another(spec, &upstream, &needed);
        if let (true, Some(i)) = (alone, each_index) {
            needed.insert(upstream, Needed::One(i));
        }
    }
    let mut own = Some(cell);
    let planned = build(source, spec, &|kind| kind.code(), &mut |grid,
                                                                 _,
                                                                 _|
     -> Result<
        (Vec<CellPlan>, Vec<ConfigTail>),
        Unusable,
    > {
        let name = &grid.stage.name;
        let header_stage =
            (header.stages.iter().find(|s| &s.name == name)).ok_or(Unusable::Index)?;
        let tails = header_stage.tails.clone();
        let positions: Vec<usize> = if name == stage {
            return Ok((vec![own.take().ok_or(Unusable::Index)?], tails));
        } else {
            match needed.get(name) {
                None => Vec::new(),
                Some(Needed::One(i)) => vec![*i],
                Some(Needed::All) => (0..header_stage.count).collect(),
            }
        };
        let cells = positions
            .into_iter()
            .map(|i| {
                (i < header_stage.count)
                    .then(|| files.read_cell(header_stage.first + i, header_stage))
                    .flatten()
                    .map(|(cell, _)| cell)
                    .ok_or(Unusable::Index)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok((cells, tails))
    });
    match planned {
        Ok(plan) => Ok(Some(plan)),
        Err(Unusable::Spec(e)) => Err(e),
        Err(Unusable::Index) => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn experiment(name: &str) -> (SpecSource, ExperimentSpec) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../experiments")
            .join(name);
        let source = SpecSource::read(&path).expect("spec");
        let spec = crate::load::load(&source).expect("parses");
        (source, spec)
    }

    /// Every cell of every stage of paper.toml (each inputs, whole-stage inputs, ranked
    /// selections) read back from the index is the cell planned in full, with the inputs
    /// the full plan gives it.
    #[test]
    fn a_task_plan_from_the_index_holds_the_cells_of_the_full_plan() {
        let (source, spec) = experiment("paper.toml");
        let full = crate::plan::plan(&source, &spec).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let store = Store::new(tmp.path(), &full.experiment);
        let key = key(&source.text);
        ensure(&store, &key, &full);
        for stage in &full.stages {
            for (index, cell) in stage.cells.iter().enumerate() {
                let scoped = task_plan(&store, &key, &source, &spec, &stage.name, index)
                    .unwrap()
                    .unwrap_or_else(|| panic!("no task plan for {}", cell.id));
                let own = &scoped.stage(&stage.name).unwrap().cells;
                assert_eq!(own.len(), 1);
                assert_eq!(format!("{:?}", own[0]), format!("{cell:?}"));
                for upstream in &stage.depends_on {
                    let read = &scoped.stage(upstream).unwrap().cells;
                    for c in read {
                        assert_eq!(format!("{:?}", full.cell(&c.id).unwrap()), format!("{c:?}"));
                    }
                    match &cell.each_input {
                        Some(id) if id.starts_with(&format!("{upstream}/")) => {
                            assert_eq!(read.len(), 1);
                            assert_eq!(&read[0].id, id);
                        }
                        _ => assert_eq!(read.len(), full.stage(upstream).unwrap().cells.len()),
                    }
                }
            }
        }
    }

    /// An index of another key, or damaged anywhere, gives no task plan (the task plans in
    /// full), never a wrong cell or a panic.
    #[test]
    fn a_stale_or_damaged_index_is_not_read() {
        let (source, spec) = experiment("quick.toml");
        let full = crate::plan::plan(&source, &spec).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let store = Store::new(tmp.path(), &full.experiment);
        let key = key(&source.text);
        ensure(&store, &key, &full);
        let last = full.stages.last().unwrap();
        let task = |k: &str| task_plan(&store, k, &source, &spec, &last.name, 0).unwrap();
        assert!(task(&key).is_some());
        let other = key.replace(&key[..1], if &key[..1] == "0" { "1" } else { "0" });
        assert!(task(&other).is_none(), "another key's index");
        assert!(
            task_plan(&store, &key, &source, &spec, &last.name, last.cells.len())
                .unwrap()
                .is_none()
        );
        let dir = dir_of(&store, &key);
        for file in ["cells.jsonl", "cells.offsets", "header.json"] {
            let path = dir.join(file);
            let good = std::fs::read(&path).unwrap();
            for at in [0, good.len() / 3, good.len() / 2, good.len() - 1] {
                let mut bad = good.clone();
                bad[at] ^= 0x5a;
                std::fs::write(&path, &bad).unwrap();
                if let Some(plan) = task(&key) {
                    // A flip the record survives (e.g. in another cell's record) still gives
                    // this task the right cell.
                    let cell = &plan.stage(&last.name).unwrap().cells[0];
                    assert_eq!(cell.config_hash, last.cells[0].config_hash);
                }
                std::fs::write(&path, &good[..at]).unwrap();
                if let Some(plan) = task(&key) {
                    let cell = &plan.stage(&last.name).unwrap().cells[0];
                    assert_eq!(cell.config_hash, last.cells[0].config_hash);
                }
            }
            std::fs::write(&path, &good).unwrap();
        }
        assert!(task(&key).is_some());
    }
}
