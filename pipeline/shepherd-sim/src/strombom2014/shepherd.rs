//! The shepherd of Strömbom et al. (2014) in its own agents' world: it stands still while
//! any agent is within 3·r_a; otherwise it drives when every agent is within
//! f(N) = r_a·N^(2/3) of the centre of mass Γ, aiming at `Γ + r_a·√N·unit(Γ − T)`, and
//! collects otherwise, aiming at `A_f + r_a·unit(A_f − Γ)` (A_f the agent furthest from Γ).
//! It steps δ_s along `unit(unit(aim − S) + e·ε̂)`. Side-to-side motion is not coded; it
//! emerges from the noise and the alternation of the two aims.

use super::agents::random_unit;
use super::params::Strombom2014Params;
use crate::clusters::{centroid, furthest_from};
use crate::geometry::Vec2;
use crate::streams::Stream;
use serde::{Deserialize, Serialize};

/// What the shepherd did in a step.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShepherdMode {
    /// An agent within 3·r_a: no move (and no draw).
    Stand,
    /// Towards the point behind the furthest agent, seen from Γ.
    Collect,
    /// Towards the point behind Γ, seen from the target.
    Drive,
}

/// The shepherd's aim under the rule, and the mode it follows (never `Stand`).
pub fn shepherd_aim(p: &Strombom2014Params, agents: &[Vec2], target: Vec2) -> (ShepherdMode, Vec2) {
    let gcm = centroid(agents.iter().copied());
    let furthest = agents[furthest_from(agents, gcm)];
    if furthest.distance(gcm) <= p.collected_radius() {
        let behind = (gcm - target).unit_or_zero() * (p.r_a * (agents.len() as f64).sqrt());
        (ShepherdMode::Drive, gcm + behind)
    } else {
        (
            ShepherdMode::Collect,
            furthest + (furthest - gcm).unit_or_zero() * p.r_a,
        )
    }
}

/// The shepherd's new position and mode, from the agents at the time it decides.
pub fn shepherd_step(
    p: &Strombom2014Params,
    agents: &[Vec2],
    shepherd: Vec2,
    target: Vec2,
    rng: &mut Stream,
) -> (Vec2, ShepherdMode) {
    let stop = 3.0 * p.r_a;
    if agents
        .iter()
        .any(|a| a.distance_squared(shepherd) < stop * stop)
    {
        return (shepherd, ShepherdMode::Stand);
    }
    let (mode, aim) = shepherd_aim(p, agents, target);
    let direction = ((aim - shepherd).unit_or_zero() + random_unit(rng) * p.e).unit_or_zero();
    (shepherd + direction * p.delta_s, mode)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::streams::stream;

    #[test]
    fn stands_near_an_agent_collects_a_straggler_and_drives_a_tight_flock() {
        let p = Strombom2014Params::preset(super::super::Strombom2014Preset::Table1, 10, 9);
        let mut agents = vec![Vec2::new(50.0, 50.0); 9];
        agents.push(Vec2::new(90.0, 50.0));
        let target = Vec2::ZERO;
        let near = Vec2::new(55.0, 50.0);
        assert_eq!(
            shepherd_step(&p, &agents, near, target, &mut stream(0)),
            (near, ShepherdMode::Stand)
        );
        let (mode, aim) = shepherd_aim(&p, &agents, target);
        assert_eq!(mode, ShepherdMode::Collect);
        assert!((aim - Vec2::new(92.0, 50.0)).norm() < 1e-12);
        agents[9] = Vec2::new(51.0, 50.0);
        let (mode, aim) = shepherd_aim(&p, &agents, target);
        assert_eq!(mode, ShepherdMode::Drive);
        let gcm = Vec2::new(50.1, 50.0);
        let expected = gcm + gcm.unit_or_zero() * (2.0 * 10f64.sqrt());
        assert!((aim - expected).norm() < 1e-9);
        let (moved, _) = shepherd_step(&p, &agents, Vec2::new(0.0, 0.0), target, &mut stream(0));
        assert!((moved.norm() - p.delta_s).abs() < 1e-12);
    }
}
