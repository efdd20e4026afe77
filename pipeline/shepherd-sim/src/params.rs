//! Table 1: the sheep and sheepdog parameters, with the two readings of SPEC §1.

use crate::error::{non_negative, positive, ParamError};
use serde::{Deserialize, Serialize};

/// Which reading of Table 1 to use (SPEC §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SheepPreset {
    /// Separation outweighs cohesion and the dog (1.5) is faster than the sheep (1.0), as in
    /// Strömbom et al. and the paper's premise of the dog's physical superiority.
    #[default]
    Paper,
    /// Table 1 as the text extraction reads it: the dog (1.0) slower than the sheep (1.5).
    PaperLiteral,
    /// `paper` with the extraction's digits `0.4 45 5` split the other way, `0.4 4 55`:
    /// the dog is felt within R_πβ = 4 and sheep attract within R_Λ = 55. This reading fits
    /// two of the paper's findings that the `paper` reading contradicts: Algorithm 1 starts
    /// the dog just outside the sheep's R_πβ (`D⁰_aβ = R_πβ + d₀` is 5 in a 60-wide field,
    /// not 46), and the main env is solved in about the paper's 1,710 steps.
    #[serde(rename = "paper-4-55")]
    Paper4_55,
}

/// Sheep (Eq. 2) and dog parameters of Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SheepParams {
    /// R_ππ: separation radius; sheep closer than this push apart.
    pub r_separation: f64,
    /// R_πβ: the dog's influence range; sheep closer than this flee the dog.
    pub r_dog: f64,
    /// R_Λ: attraction range; neighbours closer than this attract (and define clusters).
    pub r_cohesion: f64,
    /// W_ππ: weight of the separation force.
    pub w_separation: f64,
    /// W_πβ: weight of the dog-repulsion force.
    pub w_dog: f64,
    /// W_Λ: weight of the cohesion force.
    pub w_cohesion: f64,
    /// V_π: maximum sheep speed per step.
    pub v_sheep: f64,
    /// V_β: maximum dog speed per step.
    pub v_dog: f64,
}

impl SheepParams {
    pub fn preset(preset: SheepPreset) -> Self {
        match preset {
            SheepPreset::Paper => SheepParams {
                r_separation: 0.4,
                r_dog: 45.0,
                r_cohesion: 5.0,
                w_separation: 2.0,
                w_dog: 1.0,
                w_cohesion: 1.05,
                v_sheep: 1.0,
                v_dog: 1.5,
            },
            SheepPreset::Paper4_55 => SheepParams {
                r_dog: 4.0,
                r_cohesion: 55.0,
                ..SheepParams::preset(SheepPreset::Paper)
            },
            SheepPreset::PaperLiteral => SheepParams {
                r_separation: 0.4,
                r_dog: 45.0,
                r_cohesion: 5.0,
                w_separation: 1.05,
                w_dog: 1.0,
                w_cohesion: 2.0,
                v_sheep: 1.5,
                v_dog: 1.0,
            },
        }
    }

    /// Rejects negative radii and weights and non-positive speeds, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("sheep.r_separation", self.r_separation)?;
        non_negative("sheep.r_dog", self.r_dog)?;
        non_negative("sheep.r_cohesion", self.r_cohesion)?;
        non_negative("sheep.w_separation", self.w_separation)?;
        non_negative("sheep.w_dog", self.w_dog)?;
        non_negative("sheep.w_cohesion", self.w_cohesion)?;
        positive("sheep.v_sheep", self.v_sheep)?;
        positive("sheep.v_dog", self.v_dog)?;
        Ok(())
    }
}

impl Default for SheepParams {
    fn default() -> Self {
        SheepParams::preset(SheepPreset::Paper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_differ_as_spec_says() {
        let p = SheepParams::preset(SheepPreset::Paper);
        let l = SheepParams::preset(SheepPreset::PaperLiteral);
        p.validate().unwrap();
        l.validate().unwrap();
        assert!(p.v_dog > p.v_sheep);
        assert!(l.v_dog < l.v_sheep);
        assert!(p.w_separation > p.w_cohesion);
        let alt = SheepParams::preset(SheepPreset::Paper4_55);
        alt.validate().unwrap();
        assert_eq!((alt.r_dog, alt.r_cohesion), (4.0, 55.0));
        assert_eq!(
            SheepParams {
                r_dog: 45.0,
                r_cohesion: 5.0,
                ..alt
            },
            p
        );
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let p = SheepParams {
            v_sheep: 0.0,
            ..SheepParams::default()
        };
        let e = p.validate().unwrap_err();
        assert_eq!(e.parameter, "sheep.v_sheep");
        assert!(e.to_string().contains("sheep.v_sheep") && e.to_string().contains('0'));
        let p = SheepParams {
            r_cohesion: -1.0,
            ..SheepParams::default()
        };
        assert_eq!(p.validate().unwrap_err().parameter, "sheep.r_cohesion");
    }
}
