//! Eq. 5, the mode-selection state, and the option reward of §5.2.2.

use crate::clusters::Flock;
use crate::geometry::Vec2;
use crate::herding::Goal;

/// Eq. 5: `(μ_nb/(N−1), σ_nb/(N−1), D(π*,β)/L, mean_i D(π_i,G)/L, mean_i D(π_i,β)/L,
/// mean_i D(π_i,π*)/L)`, neighbours counted within R_Λ (population SD; N−1 floored at 1).
pub fn mode_state(sheep: &[Vec2], dog: Vec2, goal: &Goal, flock: &Flock, side: f64) -> [f64; 6] {
    let n = sheep.len() as f64;
    let others = (n - 1.0).max(1.0);
    let counts = &flock.neighbour_counts;
    let mean_nb = counts.iter().map(|&c| f64::from(c)).sum::<f64>() / n;
    let var_nb = counts
        .iter()
        .map(|&c| (f64::from(c) - mean_nb).powi(2))
        .sum::<f64>()
        / n;
    let furthest = sheep[flock.furthest];
    let mean_dist = |to: Vec2| sheep.iter().map(|p| p.distance(to)).sum::<f64>() / n / side;
    [
        mean_nb / others,
        var_nb.sqrt() / others,
        furthest.distance(dog) / side,
        mean_dist(goal.centre),
        mean_dist(dog),
        mean_dist(furthest),
    ]
}

/// The reward at the end of an option of τ steps: +30 on success, else −0.005·τ.
pub fn option_reward(success: bool, tau: u32) -> f64 {
    if success {
        30.0
    } else {
        -0.005 * f64::from(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clusters::FlockKernel;

    #[test]
    fn eq5_on_a_hand_made_state() {
        // Three sheep on a line, 3 apart (chain of neighbours within R_Λ = 5), plus a far one.
        let sheep = [
            Vec2::new(0.0, 0.0),
            Vec2::new(3.0, 0.0),
            Vec2::new(6.0, 0.0),
            Vec2::new(30.0, 0.0),
        ];
        let mut flock = Flock::default();
        FlockKernel::new().analyse(&sheep, 5.0, &mut flock);
        let dog = Vec2::new(30.0, 10.0);
        let goal = Goal {
            centre: Vec2::new(0.0, 10.0),
            radius: 5.0,
        };
        let s = mode_state(&sheep, dog, &goal, &flock, 100.0);
        // Neighbour counts 1, 2, 1, 0: mean 1, SD sqrt(0.5); N − 1 = 3.
        assert!((s[0] - 1.0 / 3.0).abs() < 1e-12);
        assert!((s[1] - 0.5f64.sqrt() / 3.0).abs() < 1e-12);
        // GCM = (9.75, 0): π* is the sheep at 30, 10 from the dog.
        assert_eq!(flock.furthest, 3);
        assert!((s[2] - 0.1).abs() < 1e-12);
        let mean = |d: [f64; 4]| d.iter().sum::<f64>() / 4.0 / 100.0;
        let g = |x: f64| (x * x + 100.0f64).sqrt();
        assert!((s[3] - mean([g(0.0), g(3.0), g(6.0), g(30.0)])).abs() < 1e-12);
        assert!((s[4] - mean([g(30.0), g(27.0), g(24.0), g(0.0)])).abs() < 1e-12);
        assert!((s[5] - mean([30.0, 27.0, 24.0, 0.0])).abs() < 1e-12);
    }

    #[test]
    fn option_rewards() {
        assert_eq!(option_reward(true, 4), 30.0);
        assert!((option_reward(false, 10) + 0.05).abs() < 1e-15);
    }
}
