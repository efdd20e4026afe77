//! How `reset(seed=...)` maps onto the simulator's streams (docs/model.md §8).
//!
//! A reset with seed `s` starts the episode whose scenario is drawn from
//! `shepherd_sim::streams::stream(s)`: the runner draws evaluation scenario `i` from
//! `stream(scenario_seed_i)` the same way, so a `scenario_seed` of an evaluation table, given
//! to `reset`, replays that scenario. The `k`-th reset without a seed after it uses
//! `derive_indexed(s, k)`.

use pyo3::prelude::*;
use shepherd_sim::streams;

/// The scenario seeds of one environment's episodes.
#[derive(Debug, Clone, Copy, Default)]
pub struct SeedSchedule {
    base: u64,
    episode: u64,
}

impl SeedSchedule {
    /// The seed of an episode reset with `seed`; later episodes derive from it.
    pub fn reseed(&mut self, seed: u64) -> u64 {
        self.base = seed;
        self.episode = 0;
        seed
    }

    /// The seed of the next episode reset without a seed.
    pub fn next_seed(&mut self) -> u64 {
        self.episode += 1;
        streams::derive_indexed(self.base, self.episode)
    }

    /// `reseed(seed)` when a seed is given, else `next_seed()`.
    pub fn episode_seed(&mut self, seed: Option<u64>) -> u64 {
        match seed {
            Some(s) => self.reseed(s),
            None => self.next_seed(),
        }
    }
}

/// The seed of the child stream `label` of `parent` (`shepherd_sim::streams::derive_seed`).
#[pyfunction]
pub fn derive_seed(parent: u64, label: &str) -> u64 {
    streams::derive_seed(parent, label)
}

/// The seed of the `index`-th child of `parent` (`shepherd_sim::streams::derive_indexed`).
#[pyfunction]
pub fn derive_indexed(parent: u64, index: u64) -> u64 {
    streams::derive_indexed(parent, index)
}

/// The scenario seeds of an experiment's evaluation set, as the runner derives them:
/// scenario `i` of set `name` in `experiment` (root seed `seed`, 0 unless the spec sets
/// one) has `derive_indexed(derive_seed(derive_seed(seed, experiment), "eval-set/<name>"), i)`.
#[pyfunction]
#[pyo3(signature = (experiment, name, scenarios, seed = 0))]
pub fn eval_set_seeds(experiment: &str, name: &str, scenarios: u64, seed: u64) -> Vec<u64> {
    let root = streams::derive_seed(seed, experiment);
    let set = streams::derive_seed(root, &format!("eval-set/{name}"));
    (0..scenarios)
        .map(|i| streams::derive_indexed(set, i))
        .collect()
}
