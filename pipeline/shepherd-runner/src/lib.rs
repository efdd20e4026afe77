//! The experiment runner of the shepherding reproduction.
//!
//! An experiment is one TOML file (`experiments/*.toml`) mirroring the type tree in
//! [`spec`]: named evaluation sets and stages, each stage a *kind* (a module under
//! [`stages`]) with parameters, dependencies, input-selection rules and grid axes. The
//! runner expands the grid into cells ([`plan`]), runs them in dependency order on a rayon
//! pool ([`run`]), and keeps every cell's outputs in a checksummed, resumable artifact
//! store ([`store`]). The simulation stays pure; files, threads and progress live here.
//!
//! | concern | module |
//! |---|---|
//! | the spec's type tree | [`spec`] |
//! | reading a spec, locating errors in it | [`source`], [`load`] |
//! | names allowed in paths | [`names`] |
//! | the plan: cells, seeds, resolved configs | [`plan`], [`dag`], [`grid`] |
//! | a plan written once, read a cell at a time by `--cell-index` tasks | [`plan_index`] |
//! | the stage-kind trait and the registry | [`stage`], [`stages`] |
//! | selecting upstream cells (e.g. top 3 by success) | [`select`] |
//! | the artifact store, manifests | [`store`], [`manifest`] (files written by `shepherd_files`) |
//! | many runners on one store: per-cell claims, `status`, Slurm job arrays | [`claims`], [`status`], [`slurm`] |
//! | Parquet tables | [`tables`] |
//! | scheduling, progress, sharding | [`run`], [`progress`], [`shard`] |
//! | `expand` and `verify` | [`expand`], [`verify`] |
//! | the report: gathering cells for `shepherd-report`, writing it | [`report_input`], [`report`], [`machine`] |

#![forbid(unsafe_code)]

pub mod claims;
pub mod dag;
pub mod error;
pub mod expand;
pub mod grid;
pub mod hash;
pub mod load;
pub mod machine;
pub mod manifest;
pub mod names;
pub mod parameters;
pub mod plan;
pub mod plan_index;
pub mod progress;
pub mod provenance;
pub mod report;
pub mod report_input;
pub mod run;
pub mod select;
pub mod shard;
pub mod slurm;
pub mod source;
pub mod spec;
pub mod stage;
pub mod stages;
pub mod status;
pub mod store;
pub mod summary;
pub mod tables;
pub mod verify;
pub mod world_config;
