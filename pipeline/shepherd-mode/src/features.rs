//! Features of the mode state (Eq. 5): a bias plus tile coders over chosen groups of its
//! six components, all sharing one binary feature vector. The default groups are each
//! component alone (an additive model, quick to learn) and one coarse joint tiling of all
//! six (so the preference can depend on combinations).

use serde::{Deserialize, Serialize};
use shepherd_learn::tiles::{TileCoder, TileCoding, TileCodingError};

/// Names of the Eq. 5 components, in order, for configs and reports.
pub const MODE_STATE_NAMES: [&str; 6] = [
    "mean_neighbours",
    "sd_neighbours",
    "dog_to_furthest",
    "sheep_to_goal",
    "sheep_to_dog",
    "sheep_to_furthest",
];

/// One tile coder over some components of Eq. 5.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureGroup {
    /// Indices into Eq. 5 (0 = μ_nb/(N−1), …, 5 = mean D(π_i, π*)/L).
    pub dims: Vec<usize>,
    pub tiling: TileCoding,
}

/// The whole feature layout; saved with every mode policy.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModeFeatureConfig {
    /// The tile coders, each `{ dims, tiling }`: `dims` index the Eq. 5 components (0 =
    /// μ_nb/(N−1), …, 5 = mean D(π_i, π*)/L), `tiling` as the push basis's tilings; the
    /// features are every coder's, one after the other.
    pub groups: Vec<FeatureGroup>,
}

/// Ranges of the Eq. 5 components: counts are fractions of N−1; distances over L lie in
/// [0, √2] but rarely beyond 1, and the coder clips.
const RANGES: [[f64; 2]; 6] = [
    [0.0, 1.0],
    [0.0, 0.5],
    [0.0, 1.0],
    [0.0, 1.0],
    [0.0, 1.0],
    [0.0, 0.6],
];

impl Default for ModeFeatureConfig {
    fn default() -> Self {
        let mut groups: Vec<FeatureGroup> = (0..6)
            .map(|d| FeatureGroup {
                dims: vec![d],
                tiling: TileCoding {
                    tilings: 4,
                    tiles: vec![8],
                    ranges: vec![RANGES[d]],
                },
            })
            .collect();
        groups.push(FeatureGroup {
            dims: (0..6).collect(),
            tiling: TileCoding {
                tilings: 4,
                tiles: vec![3; 6],
                ranges: RANGES.to_vec(),
            },
        });
        ModeFeatureConfig { groups }
    }
}

/// The built feature map.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeFeatures {
    config: ModeFeatureConfig,
    coders: Vec<(Vec<usize>, TileCoder, usize)>,
    features: usize,
    active: usize,
}

impl ModeFeatures {
    pub fn new(config: ModeFeatureConfig) -> Result<Self, TileCodingError> {
        // Feature 0 is the bias.
        let (mut base, mut active, mut coders) = (1, 1, Vec::new());
        for (g, group) in config.groups.iter().enumerate() {
            if group.dims.is_empty() || group.dims.iter().any(|&d| d >= 6) {
                return Err(TileCodingError(format!(
                    "features.groups[{g}].dims = {:?}: must name components 0..=5 of Eq. 5",
                    group.dims
                )));
            }
            if group.dims.len() != group.tiling.tiles.len() {
                return Err(TileCodingError(format!(
                    "features.groups[{g}]: {} dims but {} tile counts",
                    group.dims.len(),
                    group.tiling.tiles.len()
                )));
            }
            let coder = TileCoder::new(group.tiling.clone())?;
            let n = coder.features();
            active += coder.tilings();
            coders.push((group.dims.clone(), coder, base));
            base += n;
        }
        Ok(ModeFeatures {
            config,
            coders,
            features: base,
            active,
        })
    }

    pub fn config(&self) -> &ModeFeatureConfig {
        &self.config
    }

    pub fn features(&self) -> usize {
        self.features
    }

    /// Active features per state (the same for every state).
    pub fn active_per_state(&self) -> usize {
        self.active
    }

    /// The active feature indices of an Eq. 5 state, into `active` (cleared first).
    pub fn observe(&self, state: &[f64; 6], active: &mut Vec<usize>) {
        active.clear();
        active.push(0);
        let mut x = [0.0; 6];
        for (dims, coder, base) in &self.coders {
            for (k, &d) in dims.iter().enumerate() {
                x[k] = state[d];
            }
            coder.push_active(&x[..dims.len()], *base, active);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_layout_activates_a_fixed_number_of_features_in_range() {
        let f = ModeFeatures::new(ModeFeatureConfig::default()).unwrap();
        let mut active = Vec::new();
        for state in [
            [0.0; 6],
            [1.0; 6],
            [0.3, 0.1, 0.5, 0.2, 0.9, 0.05],
            [f64::NAN, 9.0, -1.0, 0.5, 0.5, 0.5],
        ] {
            f.observe(&state, &mut active);
            assert_eq!(active.len(), f.active_per_state());
            assert!(active.iter().all(|&i| i < f.features()));
            let mut unique = active.clone();
            unique.sort_unstable();
            unique.dedup();
            assert_eq!(unique.len(), active.len());
        }
    }

    #[test]
    fn bad_groups_are_refused() {
        let mut c = ModeFeatureConfig::default();
        c.groups[0].dims = vec![7];
        assert!(ModeFeatures::new(c).unwrap_err().0.contains("groups[0]"));
    }
}
