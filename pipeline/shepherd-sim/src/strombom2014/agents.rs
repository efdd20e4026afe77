//! The agent update of Strömbom et al. (2014), synchronous over the flock.
//!
//! An agent with the shepherd within r_s reacts:
//! `H' = h·Ĥ + c·Ĉ + ρ_a·R̂^a + ρ_s·R̂^s + e·ε̂`, `A' = A + δ·unit(H')`, with
//! `C = LCM − A` (the mean of its n nearest others), `R^a = Σ_{|A−A_j| < r_a} unit(A − A_j)`,
//! `R^s = A − S` and ε̂ a uniformly random unit vector. Farther away it grazes: with
//! probability p it steps δ (direction: [`GrazingStep`]); repulsion from close agents acts
//! as [`GrazingRepulsion`] says. Random draws are taken agent by agent in index order: a
//! reacting agent one angle, a grazing one a uniform for p and, when it moves, one angle.

use super::params::{GrazingRepulsion, GrazingStep, StandingHeading, Strombom2014Params};
use crate::geometry::{unit_away, Vec2};
use crate::nearest::NearestKernel;
use crate::neighbours::NeighbourGrid;
use crate::streams::Stream;
use rand::Rng;

/// A uniformly random unit vector ε̂.
pub(crate) fn random_unit(rng: &mut Stream) -> Vec2 {
    Vec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU))
}

/// Reusable buffers for the agent update, so a step allocates nothing after the first.
#[derive(Debug, Clone, Default)]
pub struct AgentKernel {
    nearest: NearestKernel,
    close: NeighbourGrid,
    repulsion: Vec<Vec2>,
    next: Vec<Vec2>,
}

impl AgentKernel {
    pub fn new(nearest: NearestKernel) -> Self {
        AgentKernel {
            nearest,
            ..AgentKernel::default()
        }
    }

    /// One synchronous step of every agent against the shepherd at `shepherd`.
    pub fn step(
        &mut self,
        p: &Strombom2014Params,
        agents: &mut [Vec2],
        headings: &mut [Vec2],
        shepherd: Vec2,
        rng: &mut Stream,
    ) {
        let count = agents.len();
        // R^a: the sum of unit vectors away from every agent within r_a (each pair once).
        self.repulsion.clear();
        self.repulsion.resize(count, Vec2::ZERO);
        let repulsion = &mut self.repulsion;
        self.close
            .for_each_pair_within(agents, p.r_a, |i, j, _, _| {
                let away = unit_away(agents[i], agents[j], i, j);
                repulsion[i] += away;
                repulsion[j] -= away;
            });
        let r_s2 = p.r_s * p.r_s;
        if agents.iter().any(|a| a.distance_squared(shepherd) < r_s2) {
            self.nearest.prepare(agents, p.n_nearest);
        }
        self.next.clear();
        for i in 0..count {
            let a = agents[i];
            let r_a = self.repulsion[i].unit_or_zero();
            let heading = if a.distance_squared(shepherd) < r_s2 {
                let lcm = self.nearest.local_centre(agents, i);
                let h = headings[i] * p.h
                    + (lcm - a).unit_or_zero() * p.c
                    + r_a * p.rho_a
                    + (a - shepherd).unit_or_zero() * p.rho_s
                    + random_unit(rng) * p.e;
                Some(h.unit_or_zero())
            } else {
                graze(p, headings[i], r_a, rng)
            };
            match heading {
                Some(h) => {
                    self.next.push(a + h * p.delta);
                    headings[i] = h;
                }
                None => {
                    self.next.push(a);
                    if p.standing_heading == StandingHeading::Clear {
                        headings[i] = Vec2::ZERO;
                    }
                }
            }
        }
        agents.copy_from_slice(&self.next);
    }
}

/// The heading of a grazing agent this step (previous heading `h`, normalised repulsion
/// `r_a`), or `None` when it stands.
fn graze(p: &Strombom2014Params, h: Vec2, r_a: Vec2, rng: &mut Stream) -> Option<Vec2> {
    let moves = rng.random::<f64>() < p.p_graze;
    let g = if moves {
        match p.grazing_step {
            GrazingStep::RandomDirection => random_unit(rng),
            GrazingStep::Inertial => (h * p.h + random_unit(rng) * p.e).unit_or_zero(),
        }
    } else {
        Vec2::ZERO
    };
    let repelled = r_a != Vec2::ZERO;
    match p.grazing_repulsion {
        GrazingRepulsion::Always if moves || repelled => Some((r_a * p.rho_a + g).unit_or_zero()),
        GrazingRepulsion::WhenGrazing if moves => Some((g + r_a * p.rho_a).unit_or_zero()),
        GrazingRepulsion::Off if moves => Some(g),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::streams::stream;

    fn params() -> Strombom2014Params {
        Strombom2014Params::preset(super::super::Strombom2014Preset::Table1, 3, 2)
    }

    #[test]
    fn a_reacting_agent_steps_exactly_delta() {
        let p = params();
        let mut agents = vec![
            Vec2::new(10.0, 10.0),
            Vec2::new(11.0, 10.0),
            Vec2::new(20.0, 20.0),
        ];
        let mut headings = vec![Vec2::ZERO; 3];
        let before = agents.clone();
        AgentKernel::default().step(
            &p,
            &mut agents,
            &mut headings,
            Vec2::new(5.0, 5.0),
            &mut stream(1),
        );
        for (a, b) in agents.iter().zip(&before) {
            assert!((a.distance(*b) - p.delta).abs() < 1e-12);
        }
    }

    #[test]
    fn grazing_agents_far_apart_without_p_stand_still() {
        let p = Strombom2014Params {
            p_graze: 0.0,
            ..params()
        };
        let mut agents = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(0.0, 10.0),
        ];
        let mut headings = vec![Vec2::new(1.0, 0.0); 3];
        let before = agents.clone();
        AgentKernel::default().step(
            &p,
            &mut agents,
            &mut headings,
            Vec2::new(500.0, 500.0),
            &mut stream(1),
        );
        assert_eq!(agents, before);
        assert_eq!(headings, vec![Vec2::new(1.0, 0.0); 3]);
    }

    #[test]
    fn grazing_repulsion_always_separates_close_agents() {
        let p = Strombom2014Params {
            p_graze: 0.0,
            ..params()
        };
        let start = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(50.0, 50.0),
        ];
        let far = Vec2::new(500.0, 500.0);
        let mut agents = start.clone();
        AgentKernel::default().step(&p, &mut agents, &mut [Vec2::ZERO; 3], far, &mut stream(1));
        assert_eq!(agents[0], Vec2::new(-1.0, 0.0));
        assert_eq!(agents[1], Vec2::new(2.0, 0.0));
        assert_eq!(agents[2], start[2]);
        for rule in [GrazingRepulsion::WhenGrazing, GrazingRepulsion::Off] {
            let p = Strombom2014Params {
                grazing_repulsion: rule,
                ..p
            };
            let mut agents = start.clone();
            AgentKernel::default().step(&p, &mut agents, &mut [Vec2::ZERO; 3], far, &mut stream(1));
            assert_eq!(agents, start, "{rule:?}");
        }
    }
}
