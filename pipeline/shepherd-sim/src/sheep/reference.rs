//! Eq. 2 written the obvious way: per sheep, over every other sheep, the terms in the order
//! docs/model.md, Eq. 2 gives them. It costs O(N²) a step and allocates, so the simulator runs
//! [`SheepKernel::step`](super::SheepKernel::step) instead, which computes the same update
//! with a neighbour grid and SIMD sweeps. The two agree up to rounding (they sum in different
//! orders), which the tests beside the kernel check; this one is for reading and for checking.

use super::{dog_repulsion, eq2_move};
use crate::field::Field;
use crate::geometry::{unit_away, Vec2};
use crate::params::SheepParams;

/// Eq. 2, one synchronous step of every sheep from the positions at `t` and the dog's new
/// position. For sheep i, with `d_ij = ‖P_j − P_i‖` and `unit(0) = 0`:
///
/// - cohesion `F_Λ = unit(mean{P_j : d_ij < R_Λ, j ≠ i} − P_i)`, 0 without neighbours;
/// - separation `F_ππ = unit(Σ_{j ≠ i, d_ij < R_ππ} unit(P_i − P_j))`;
/// - dog repulsion `F_πβ = unit(P_i − P_β) / d` when `d = ‖P_i − P_β‖ < R_πβ`, else 0;
/// - `v_i = W_Λ F_Λ + W_ππ F_ππ + W_πβ F_πβ`, scaled down to norm `V_π` if longer;
/// - `P_i ← clamp(P_i + v_i)` to the field.
///
/// A sheep that does not respond (`respond = "dog-in-range"` with the dog out of range)
/// stays where it is.
pub fn reference_sheep_step(
    params: &SheepParams,
    field: &Field,
    sheep: &[Vec2],
    dog: Vec2,
) -> Vec<Vec2> {
    let n = sheep.len();
    let mut next = Vec::with_capacity(n);
    for (i, &p_i) in sheep.iter().enumerate() {
        if !params.responds(p_i, dog) {
            next.push(p_i);
            continue;
        }
        let (mut neighbour_sum, mut neighbours) = (Vec2::ZERO, 0usize);
        let mut away = Vec2::ZERO;
        for (j, &p_j) in sheep.iter().enumerate().filter(|&(j, _)| j != i) {
            let d_ij = p_i.distance(p_j);
            if d_ij < params.r_cohesion {
                neighbour_sum += p_j;
                neighbours += 1;
            }
            if d_ij < params.r_separation {
                // Coincident sheep take the pair's fallback direction instead of NaN.
                away += unit_away(p_i, p_j, i, j);
            }
        }
        let f_cohesion = if neighbours == 0 {
            Vec2::ZERO
        } else {
            (neighbour_sum / neighbours as f64 - p_i).unit_or_zero()
        };
        let f_separation = away.unit_or_zero();
        let f_dog = dog_repulsion(p_i, dog, params.r_dog, i, n);
        next.push(eq2_move(
            params,
            field,
            p_i,
            f_cohesion,
            f_separation,
            f_dog,
        ));
    }
    next
}
