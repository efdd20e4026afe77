//! A trained pushing policy: the feature layout, the Gaussian actor's mean weights and σ,
//! and the critic, with the metadata of the run that made it. Acts greedily (the mean
//! action) as a [`PushController`], and saves to and loads from bytes (see
//! [`crate::policy_bytes`]).

use crate::approx::tanh;
use crate::controller::PushController;
use crate::error::PolicyFileError;
use crate::gaussian::MeanSquash;
use crate::policy_bytes::{decode, encode};
use crate::push_basis::{PushBasis, PushFeatureLayout, PushObservation, PushView};
use ndarray::{Array1, Array2, Ix1, Ix2};
use serde::{Deserialize, Serialize};
use shepherd_sim::Vec2;

/// The `kind` of a push policy buffer.
pub const PUSH_POLICY_KIND: &str = "push-gaussian";

/// Everything stored beside the weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushPolicyMeta {
    /// What every feature index means.
    pub layout: PushFeatureLayout,
    /// How the actor's linear mean is kept in [−1, 1].
    pub squash: MeanSquash,
    /// σ per action component at the end of training.
    pub sigma: [f64; 2],
    /// FNV-1a of the training configuration's JSON.
    pub training_config_hash: String,
    /// The run's seed.
    pub seed: u64,
    /// Training episodes run.
    pub episodes: usize,
}

/// A pushing policy ready to act.
#[derive(Debug, Clone)]
pub struct PushPolicy {
    /// Layout and provenance.
    pub meta: PushPolicyMeta,
    /// θ: `[features, 2]`, the mean's weights in the basis frame.
    pub actor: Array2<f64>,
    /// w: `[features]`, the critic.
    pub critic: Array1<f64>,
    basis: PushBasis,
    observation: PushObservation,
}

impl PartialEq for PushPolicy {
    fn eq(&self, other: &Self) -> bool {
        self.meta == other.meta && self.actor == other.actor && self.critic == other.critic
    }
}

impl PushPolicy {
    /// A policy from its parts; the weights must fit the layout.
    pub fn new(
        meta: PushPolicyMeta,
        actor: Array2<f64>,
        critic: Array1<f64>,
    ) -> Result<Self, PolicyFileError> {
        let basis = PushBasis::new(meta.layout.clone())
            .map_err(|e| PolicyFileError::Header(e.to_string()))?;
        let n = basis.features();
        check_shape("actor", &[n, 2], actor.shape())?;
        check_shape("critic", &[n], critic.shape())?;
        Ok(PushPolicy {
            meta,
            actor,
            critic,
            basis,
            observation: PushObservation::default(),
        })
    }

    /// The greedy action (the actor's mean, clipped to [−1, 1]) in field axes.
    pub fn greedy(&mut self, view: &PushView) -> Vec2 {
        self.basis.observe(view, &mut self.observation);
        let mut m = [0.0; 2];
        for &i in &self.observation.active {
            m[0] += self.actor[[i, 0]];
            m[1] += self.actor[[i, 1]];
        }
        if self.meta.squash == MeanSquash::Tanh {
            m = m.map(tanh);
        }
        let m = m.map(|v| v.clamp(-1.0, 1.0));
        self.observation.frame.to_field(Vec2::new(m[0], m[1]))
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        encode(
            PUSH_POLICY_KIND,
            &self.meta,
            &[
                ("actor", &self.actor.clone().into_dyn()),
                ("critic", &self.critic.clone().into_dyn()),
            ],
        )
    }

    /// Reads a push policy, checking its arrays against its own feature layout.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, PolicyFileError> {
        let (header, arrays) = decode::<PushPolicyMeta>(bytes, PUSH_POLICY_KIND)?;
        let names: Vec<&str> = header.arrays.iter().map(|a| a.name.as_str()).collect();
        if names != ["actor", "critic"] {
            return Err(PolicyFileError::Header(format!(
                "expected the arrays [\"actor\", \"critic\"], found {names:?}"
            )));
        }
        let mut arrays = arrays.into_iter();
        let (actor, critic) = (arrays.next().unwrap(), arrays.next().unwrap());
        let n = PushBasis::new(header.metadata.layout.clone())
            .map_err(|e| PolicyFileError::Header(e.to_string()))?
            .features();
        check_shape("actor", &[n, 2], actor.shape())?;
        check_shape("critic", &[n], critic.shape())?;
        let actor = actor.into_dimensionality::<Ix2>().expect("shape checked");
        let critic = critic.into_dimensionality::<Ix1>().expect("shape checked");
        PushPolicy::new(header.metadata, actor, critic)
    }

    /// [`PushPolicy::from_bytes`], refusing a policy whose feature layout is not `expected`.
    pub fn from_bytes_with_layout(
        bytes: &[u8],
        expected: &PushFeatureLayout,
    ) -> Result<Self, PolicyFileError> {
        let policy = PushPolicy::from_bytes(bytes)?;
        if &policy.meta.layout != expected {
            let json = |l: &PushFeatureLayout| serde_json::to_string(l).expect("layout serialises");
            return Err(PolicyFileError::LayoutMismatch {
                expected: json(expected),
                found: json(&policy.meta.layout),
            });
        }
        Ok(policy)
    }
}

impl PushController for PushPolicy {
    fn act(&mut self, view: &PushView) -> Vec2 {
        self.greedy(view)
    }
}

fn check_shape(name: &str, expected: &[usize], found: &[usize]) -> Result<(), PolicyFileError> {
    if expected != found {
        return Err(PolicyFileError::ArrayShape {
            name: name.to_owned(),
            expected: expected.to_vec(),
            found: found.to_vec(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::push_basis::PushBasisConfig;
    use crate::push_train::{train_push, PushTrainConfig};
    use rand::Rng;
    use shepherd_sim::push::PushEnvParams;
    use shepherd_sim::streams::stream;

    fn trained() -> PushPolicy {
        let config = PushTrainConfig {
            episodes: 150,
            env: PushEnvParams {
                side: 20.0,
                t_max: 80,
                ..PushEnvParams::default()
            },
            ..PushTrainConfig::default()
        };
        train_push(&config, 1).unwrap().policy
    }

    #[test]
    fn save_load_gives_identical_weights_and_actions() {
        let mut policy = trained();
        let bytes = policy.to_bytes();
        let mut loaded = PushPolicy::from_bytes(&bytes).unwrap();
        assert_eq!(loaded, policy);
        let bits = |a: &Array2<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&loaded.actor), bits(&policy.actor));
        assert!(
            policy.actor.iter().any(|&v| v != 0.0),
            "training changed no weight"
        );
        let mut rng = stream(4);
        let mut point = || Vec2::new(rng.random_range(0.0..20.0), rng.random_range(0.0..20.0));
        for _ in 0..500 {
            let view = PushView {
                dog: point(),
                sheep: point(),
                target: point(),
                side: 20.0,
            };
            assert_eq!(policy.act(&view), loaded.act(&view));
        }
        assert_eq!(loaded.to_bytes(), bytes);
        // The header is readable text.
        let header = String::from_utf8_lossy(&bytes[16..200]);
        assert!(header.contains("\"kind\": \"push-gaussian\""), "{header}");
    }

    #[test]
    fn truncated_other_version_and_other_layout_are_refused() {
        let policy = trained();
        let bytes = policy.to_bytes();
        for cut in [0, 10, 20, bytes.len() / 2, bytes.len() - 1] {
            assert!(matches!(
                PushPolicy::from_bytes(&bytes[..cut]).unwrap_err(),
                PolicyFileError::Truncated { .. }
            ));
        }
        let mut other = bytes.clone();
        other[8..12].copy_from_slice(&7u32.to_le_bytes());
        assert!(matches!(
            PushPolicy::from_bytes(&other).unwrap_err(),
            PolicyFileError::UnsupportedVersion { found: 7, .. }
        ));
        let coarser = PushFeatureLayout {
            basis: PushBasisConfig {
                frame: crate::tiles::TileCoding {
                    tiles: vec![6, 5, 2],
                    ..PushBasisConfig::default().frame
                },
                ..PushBasisConfig::default()
            },
            scale: 20.0,
        };
        let e = PushPolicy::from_bytes_with_layout(&bytes, &coarser).unwrap_err();
        assert!(matches!(e, PolicyFileError::LayoutMismatch { .. }), "{e}");
        assert!(PushPolicy::from_bytes_with_layout(&bytes, &policy.meta.layout).is_ok());
        // A header whose layout does not fit the stored weights.
        let meta = PushPolicyMeta {
            layout: coarser,
            ..policy.meta.clone()
        };
        let forged = encode(
            PUSH_POLICY_KIND,
            &meta,
            &[
                ("actor", &policy.actor.clone().into_dyn()),
                ("critic", &policy.critic.clone().into_dyn()),
            ],
        );
        let e = PushPolicy::from_bytes(&forged).unwrap_err();
        assert!(matches!(e, PolicyFileError::ArrayShape { .. }), "{e}");
    }
}
