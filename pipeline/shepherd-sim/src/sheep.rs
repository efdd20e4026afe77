//! Eq. 2: the sheep update. Cohesion towards the local centre of mass within R_Λ,
//! separation from sheep within R_ππ, repulsion from the dog within R_πβ (magnitude 1/d),
//! weighted, capped at V_π, then clamped to the field. All sheep move synchronously from
//! the positions at `t` and the dog's new position.

use crate::field::Field;
use crate::geometry::{fallback_direction, unit_away, Vec2};
use crate::neighbours::NeighbourGrid;
use crate::params::SheepParams;

/// Below this distance the dog-repulsion magnitude `1/d` is taken at this distance, so a
/// dog standing on a sheep gives a huge but finite force (the velocity cap then applies).
const MIN_DOG_DISTANCE: f64 = 1e-9;

/// Reusable buffers for the sheep update, so a step allocates nothing.
#[derive(Debug, Default, Clone)]
pub struct SheepKernel {
    grid: NeighbourGrid,
    cohesion: Vec<Vec2>,
    separation: Vec<Vec2>,
}

impl SheepKernel {
    pub fn new() -> Self {
        SheepKernel::default()
    }

    /// Moves every sheep one step (Eq. 2) given the dog's position (already updated).
    pub fn step(&mut self, params: &SheepParams, field: &Field, sheep: &mut [Vec2], dog: Vec2) {
        let n = sheep.len();
        self.cohesion.clear();
        self.cohesion.resize(n, Vec2::ZERO);
        self.separation.clear();
        self.separation.resize(n, Vec2::ZERO);
        let r_sep2 = params.r_separation * params.r_separation;
        let radius = params.r_cohesion.max(params.r_separation);
        let (cohesion, separation) = (&mut self.cohesion, &mut self.separation);
        let coh2 = params.r_cohesion * params.r_cohesion;
        self.grid
            .for_each_pair_within(sheep, radius, |i, j, d, d2| {
                // `d = P_j − P_i`. Cohesion: unit(mean of neighbours − P_i) is the unit of
                // the summed offsets, so the mean's 1/count never needs computing.
                if d2 < coh2 {
                    cohesion[i] += d;
                    cohesion[j] -= d;
                }
                if d2 < r_sep2 {
                    let away = if d2 > 0.0 {
                        -d / d2.sqrt()
                    } else {
                        fallback_direction(i, j)
                    };
                    separation[i] += away;
                    separation[j] -= away;
                }
            });
        for (i, p) in sheep.iter_mut().enumerate() {
            let f_cohesion = self.cohesion[i].unit_or_zero();
            let f_separation = self.separation[i].unit_or_zero();
            let f_dog = dog_repulsion(*p, dog, params.r_dog, i, n);
            let v = f_cohesion * params.w_cohesion
                + f_separation * params.w_separation
                + f_dog * params.w_dog;
            *p = field.clamp(*p + v.clamp_norm(params.v_sheep));
        }
    }
}

/// `F_πβ = unit(P_i − P_β) / d` when `d = ‖P_i − P_β‖ < R_πβ`, else 0 (Eq. 2). The dog counts
/// as agent `n` for the fallback direction when it stands exactly on the sheep.
pub fn dog_repulsion(sheep: Vec2, dog: Vec2, r_dog: f64, i: usize, n: usize) -> Vec2 {
    let d = sheep.distance(dog);
    if d < r_dog {
        unit_away(sheep, dog, i, n) / d.max(MIN_DOG_DISTANCE)
    } else {
        Vec2::ZERO
    }
}

/// The dog's move: each action component clipped to [−1, 1] (NaN counts as 0), the
/// displacement `V_β · a` rescaled to length `V_β` when `‖a‖ > 1`, then clamped to the field.
pub fn dog_step(params: &SheepParams, field: &Field, dog: Vec2, action: Vec2) -> Vec2 {
    let clip = |v: f64| if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) };
    let a = Vec2::new(clip(action.x), clip(action.y)).clamp_norm(1.0);
    field.clamp(dog + a * params.v_dog)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::SheepPreset;

    fn params() -> SheepParams {
        SheepParams::preset(SheepPreset::Paper)
    }

    fn field() -> Field {
        Field::new(100.0).unwrap()
    }

    fn far_dog() -> Vec2 {
        Vec2::new(1e6, 1e6)
    }

    #[test]
    fn cohesion_alone_moves_w_lambda_towards_the_neighbour() {
        // Two sheep 3 apart: within R_Λ = 5, outside R_ππ = 0.4; no dog in range.
        let mut sheep = vec![Vec2::new(10.0, 10.0), Vec2::new(13.0, 10.0)];
        SheepKernel::new().step(&params(), &field(), &mut sheep, far_dog());
        // W_Λ = 1.05 exceeds V_π = 1.0, so each moves exactly V_π towards the other.
        assert!((sheep[0] - Vec2::new(11.0, 10.0)).norm() < 1e-12);
        assert!((sheep[1] - Vec2::new(12.0, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn separation_outweighs_cohesion_at_close_range() {
        let mut p = params();
        p.v_sheep = 10.0; // no cap, so the weights show
        let mut sheep = vec![Vec2::new(10.0, 10.0), Vec2::new(10.2, 10.0)];
        SheepKernel::new().step(&p, &field(), &mut sheep, far_dog());
        // v_0 = W_Λ·(+x) + W_ππ·(−x) = (1.05 − 2.0)·x = −0.95 x.
        assert!((sheep[0] - Vec2::new(10.0 - 0.95, 10.0)).norm() < 1e-12);
        assert!((sheep[1] - Vec2::new(10.2 + 0.95, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn cohesion_targets_the_mean_of_neighbours_only() {
        let mut p = params();
        p.v_sheep = 10.0;
        // Neighbours at (+3, 0) and (0, +3); a third at distance 6 is outside R_Λ.
        let mut sheep = vec![
            Vec2::new(10.0, 10.0),
            Vec2::new(13.0, 10.0),
            Vec2::new(10.0, 13.0),
            Vec2::new(4.0, 10.0),
        ];
        SheepKernel::new().step(&p, &field(), &mut sheep, far_dog());
        let expected = Vec2::new(10.0, 10.0) + Vec2::new(1.0, 1.0).unit_or_zero() * 1.05;
        assert!((sheep[0] - expected).norm() < 1e-12);
    }

    #[test]
    fn dog_repulsion_is_inverse_to_distance() {
        let f = dog_repulsion(Vec2::new(10.0, 10.0), Vec2::new(6.0, 10.0), 45.0, 0, 1);
        assert!((f - Vec2::new(0.25, 0.0)).norm() < 1e-15);
        assert_eq!(
            dog_repulsion(Vec2::new(10.0, 10.0), Vec2::new(60.0, 10.0), 45.0, 0, 1),
            Vec2::ZERO
        );
        let mut sheep = vec![Vec2::new(10.0, 10.0)];
        SheepKernel::new().step(&params(), &field(), &mut sheep, Vec2::new(6.0, 10.0));
        // Lone sheep: v = W_πβ · 0.25 along +x.
        assert!((sheep[0] - Vec2::new(10.25, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn coincident_sheep_and_dog_on_a_sheep_stay_finite() {
        let mut sheep = vec![Vec2::new(5.0, 5.0); 3];
        SheepKernel::new().step(&params(), &field(), &mut sheep, Vec2::new(5.0, 5.0));
        assert!(sheep.iter().all(|p| p.is_finite()));
        assert!(sheep[0] != sheep[1] && sheep[1] != sheep[2]);
    }

    #[test]
    fn dog_step_clips_and_rescales() {
        let (p, f) = (params(), field());
        let start = Vec2::new(50.0, 50.0);
        assert!(
            (dog_step(&p, &f, start, Vec2::new(0.5, 0.0)) - Vec2::new(50.75, 50.0)).norm() < 1e-12
        );
        let diag = dog_step(&p, &f, start, Vec2::new(3.0, 3.0)) - start;
        assert!((diag.norm() - p.v_dog).abs() < 1e-12);
        assert_eq!(dog_step(&p, &f, start, Vec2::new(f64::NAN, 0.0)), start);
        assert_eq!(
            dog_step(&p, &f, Vec2::new(0.0, 0.0), Vec2::new(-1.0, -1.0)),
            Vec2::ZERO
        );
    }
}
