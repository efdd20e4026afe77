//! A mode-selection policy as it stands after training: its feature layout and the
//! weights of its softmax actor and critic; saved and loaded losslessly as bytes through
//! `shepherd_learn::policy_bytes` (the runner writes the files).

use crate::features::{ModeFeatureConfig, ModeFeatures};
use crate::options::Mode;
use ndarray::{Array1, Array2, Ix1, Ix2};
use rand::Rng;
use serde::{Deserialize, Serialize};
use shepherd_learn::policy_bytes::{decode, encode};
use shepherd_learn::softmax::SoftmaxActor;
use shepherd_learn::PolicyFileError;

const MODE_POLICY_KIND: &str = "mode-selection";

/// Human-readable metadata saved with the weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModePolicyMeta {
    pub features: ModeFeatureConfig,
    pub training_config_hash: String,
    pub seed: u64,
    /// Training episodes behind these weights (simplified + main).
    pub episodes: usize,
}

/// A frozen mode policy.
#[derive(Debug, Clone)]
pub struct ModePolicy {
    pub meta: ModePolicyMeta,
    /// θ: `[features, 2]` preferences of collect (column 0) and drive (column 1).
    pub actor: Array2<f64>,
    /// w: `[features]`.
    pub critic: Array1<f64>,
    features: ModeFeatures,
}

impl PartialEq for ModePolicy {
    fn eq(&self, other: &Self) -> bool {
        self.meta == other.meta && self.actor == other.actor && self.critic == other.critic
    }
}

impl ModePolicy {
    pub fn new(
        meta: ModePolicyMeta,
        actor: Array2<f64>,
        critic: Array1<f64>,
    ) -> Result<Self, PolicyFileError> {
        let features = ModeFeatures::new(meta.features.clone())
            .map_err(|e| PolicyFileError::Header(e.to_string()))?;
        let n = features.features();
        if actor.shape() != [n, 2] || critic.shape() != [n] {
            return Err(PolicyFileError::Header(format!(
                "weights of shapes {:?} and {:?} do not fit the layout's {n} features",
                actor.shape(),
                critic.shape()
            )));
        }
        Ok(ModePolicy {
            meta,
            actor,
            critic,
            features,
        })
    }

    pub fn features(&self) -> &ModeFeatures {
        &self.features
    }

    /// The preferences `θᵀφ(s)` of (collect, drive).
    pub fn preferences(&self, active: &[usize]) -> [f64; 2] {
        let (mut collect, mut drive) = (0.0, 0.0);
        for &i in active {
            collect += self.actor[[i, 0]];
            drive += self.actor[[i, 1]];
        }
        [collect, drive]
    }

    /// `π(·|s)` of the frozen softmax, (collect, drive), computed stably.
    pub fn probabilities(&self, active: &[usize]) -> [f64; 2] {
        let h = self.preferences(active);
        let max = h[0].max(h[1]);
        let e = [(h[0] - max).exp(), (h[1] - max).exp()];
        let total = e[0] + e[1];
        [e[0] / total, e[1] / total]
    }

    /// A mode drawn from the frozen softmax (docs/model.md §3: `actions = "sample"`).
    pub fn sample<R: Rng>(&self, active: &[usize], rng: &mut R) -> Mode {
        Mode::from_index(SoftmaxActor::sample(&self.probabilities(active), rng))
    }

    /// The mode of highest preference (collect on ties): `actions = "greedy"`.
    pub fn greedy(&self, active: &[usize]) -> Mode {
        let [collect, drive] = self.preferences(active);
        if drive > collect {
            Mode::Drive
        } else {
            Mode::Collect
        }
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        encode(
            MODE_POLICY_KIND,
            &self.meta,
            &[
                ("actor", &self.actor.clone().into_dyn()),
                ("critic", &self.critic.clone().into_dyn()),
            ],
        )
    }

    /// Reads a mode policy; any mismatch of kind, version, layout or shape is an error.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, PolicyFileError> {
        let (header, arrays) = decode::<ModePolicyMeta>(bytes, MODE_POLICY_KIND)?;
        let names: Vec<&str> = header.arrays.iter().map(|a| a.name.as_str()).collect();
        if names != ["actor", "critic"] {
            return Err(PolicyFileError::Header(format!(
                "expected the arrays [\"actor\", \"critic\"], found {names:?}"
            )));
        }
        let mut arrays = arrays.into_iter();
        let (actor, critic) = (
            arrays.next().expect("two arrays"),
            arrays.next().expect("two arrays"),
        );
        let actor = actor
            .into_dimensionality::<Ix2>()
            .map_err(|e| PolicyFileError::Header(format!("actor: {e}")))?;
        let critic = critic
            .into_dimensionality::<Ix1>()
            .map_err(|e| PolicyFileError::Header(format!("critic: {e}")))?;
        ModePolicy::new(header.metadata, actor, critic)
    }
}
