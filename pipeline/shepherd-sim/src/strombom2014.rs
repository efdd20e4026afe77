//! Strömbom et al. (2014)'s own agent model, "Solving the shepherding problem: heuristics for
//! herding autonomous, interacting agents" (J. R. Soc. Interface 11: 20140719), beside the
//! Eq. 2 sheep of Hussein et al.: agents attracted to their n nearest neighbours
//! (topological), grazing while the shepherd is beyond r_s, and the shepherd that collects
//! and drives them in an unenclosed plane (docs/model.md §9).
//!
//! | item | where |
//! |---|---|
//! | Table 1, open readings | [`Strombom2014Params`] |
//! | agent update | [`agents::AgentKernel::step`] |
//! | LCM of the n nearest neighbours | [`crate::nearest::NearestKernel`] |
//! | shepherd (stand, collect, drive) | [`shepherd::shepherd_step`] |
//! | initial conditions | [`draw_start`], [`draw_start_at_distance`] |
//! | success, time limit, episode | [`Strombom2014World::herded`], [`run_episode`] |
//!
//! An episode is a deterministic function of (params, seed): the start comes from the
//! stream `derive_seed(seed, "strombom-2014/start")` and every draw of the motion from
//! `derive_seed(seed, "strombom-2014/motion")`, so the same start can be run under every
//! open reading.

pub mod agents;
pub mod params;
pub mod shepherd;

pub use params::{
    GrazingRepulsion, GrazingStep, StandingHeading, Strombom2014Params, Strombom2014Preset,
    SuccessCriterion, UpdateOrder,
};
pub use shepherd::ShepherdMode;

#[cfg(test)]
mod tests;

use crate::clusters::centroid;
use crate::error::ParamError;
use crate::geometry::Vec2;
use crate::nearest::NearestKernel;
use crate::streams::{derive_seed, stream, Stream};
use agents::{random_unit, AgentKernel};
use rand::Rng;

/// Where an episode starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Strombom2014Start {
    pub agents: Vec<Vec2>,
    /// Each agent's initial unit heading Ĥ.
    pub headings: Vec<Vec2>,
    pub shepherd: Vec2,
    pub target: Vec2,
}

/// The paper's initial conditions in an L × L field `[0, L]²` without walls: agents
/// uniform in the upper-right quarter `[L/2, L]²` with uniformly random headings, the
/// shepherd uniform in the lower-left quarter `[0, L/2]²`, the target at the origin.
pub fn draw_start(p: &Strombom2014Params, rng: &mut Stream) -> Strombom2014Start {
    let (half, l) = (p.field_side / 2.0, p.field_side);
    let agents = (0..p.n_agents)
        .map(|_| Vec2::new(rng.random_range(half..=l), rng.random_range(half..=l)))
        .collect();
    let headings = (0..p.n_agents).map(|_| random_unit(rng)).collect();
    let shepherd = Vec2::new(rng.random_range(0.0..=half), rng.random_range(0.0..=half));
    Strombom2014Start {
        agents,
        headings,
        shepherd,
        target: Vec2::ZERO,
    }
}

/// The distance study's start (the record says only that the flock starts at distance `l`
/// from the target): the agents uniform in the disc of radius f(N) about a centre at
/// distance `l` from the target along the field's diagonal, so the flock starts collected
/// and `l` measures the drive; random headings; the shepherd at the driving distance
/// f(N) + r_a·√N from that centre in a uniformly random direction. The target is the origin.
pub fn draw_start_at_distance(
    p: &Strombom2014Params,
    distance: f64,
    rng: &mut Stream,
) -> Strombom2014Start {
    let centre = Vec2::new(1.0, 1.0) * (distance / std::f64::consts::SQRT_2);
    let radius = p.collected_radius();
    let agents = (0..p.n_agents)
        .map(|_| centre + random_unit(rng) * (radius * rng.random::<f64>().sqrt()))
        .collect();
    let headings = (0..p.n_agents).map(|_| random_unit(rng)).collect();
    let behind = radius + p.r_a * (p.n_agents as f64).sqrt();
    let shepherd = centre + random_unit(rng) * behind;
    Strombom2014Start {
        agents,
        headings,
        shepherd,
        target: Vec2::ZERO,
    }
}

/// The state of an episode and one step of it.
#[derive(Debug, Clone)]
pub struct Strombom2014World {
    pub params: Strombom2014Params,
    pub agents: Vec<Vec2>,
    pub headings: Vec<Vec2>,
    pub shepherd: Vec2,
    pub target: Vec2,
    /// What the shepherd did in the last step (`Stand` before the first).
    pub mode: ShepherdMode,
    kernel: AgentKernel,
}

impl Strombom2014World {
    /// A world from validated parameters and a start of N agents.
    pub fn new(params: Strombom2014Params, start: &Strombom2014Start) -> Result<Self, ParamError> {
        Strombom2014World::with_nearest(params, start, NearestKernel::default())
    }

    /// As [`Strombom2014World::new`], with a chosen neighbour search (benchmarks; every
    /// search gives the same trajectory).
    pub fn with_nearest(
        params: Strombom2014Params,
        start: &Strombom2014Start,
        nearest: NearestKernel,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        if start.agents.len() != params.n_agents || start.headings.len() != params.n_agents {
            return Err(ParamError::new(
                "strombom_2014.n_agents",
                params.n_agents,
                format!("the start holds {} agents", start.agents.len()),
            ));
        }
        Ok(Strombom2014World {
            params,
            agents: start.agents.clone(),
            headings: start.headings.clone(),
            shepherd: start.shepherd,
            target: start.target,
            mode: ShepherdMode::Stand,
            kernel: AgentKernel::new(nearest),
        })
    }

    /// One time step in the configured [`UpdateOrder`].
    pub fn step(&mut self, rng: &mut Stream) {
        let shepherd_moves = |w: &mut Strombom2014World, rng: &mut Stream| {
            let (s, mode) =
                shepherd::shepherd_step(&w.params, &w.agents, w.shepherd, w.target, rng);
            w.shepherd = s;
            w.mode = mode;
        };
        match self.params.update_order {
            UpdateOrder::ShepherdFirst => {
                shepherd_moves(self, rng);
                self.agents_move(rng);
            }
            UpdateOrder::AgentsFirst => {
                self.agents_move(rng);
                shepherd_moves(self, rng);
            }
        }
    }

    fn agents_move(&mut self, rng: &mut Stream) {
        self.kernel.step(
            &self.params,
            &mut self.agents,
            &mut self.headings,
            self.shepherd,
            rng,
        );
    }

    /// Whether the flock is herded: [`SuccessCriterion`] within `success_radius` (strictly)
    /// of the target.
    pub fn herded(&self) -> bool {
        let r2 = self.params.success_radius * self.params.success_radius;
        match self.params.success {
            SuccessCriterion::CentreOfMass => {
                centroid(self.agents.iter().copied()).distance_squared(self.target) < r2
            }
            SuccessCriterion::EveryAgent => self
                .agents
                .iter()
                .all(|a| a.distance_squared(self.target) < r2),
        }
    }
}

/// How an episode ended.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeOutcome {
    /// Herded within the time limit.
    pub success: bool,
    /// Steps taken: the step at which the flock was herded, or the time limit.
    pub steps: u32,
    /// Where the agents and the shepherd ended.
    pub agents: Vec<Vec2>,
    pub shepherd: Vec2,
}

/// One episode from the paper's start drawn from `seed`: see [`run_episode_traced`].
pub fn run_episode(params: &Strombom2014Params, seed: u64) -> Result<EpisodeOutcome, ParamError> {
    run_episode_traced(params, seed, |_| {})
}

/// One episode from the paper's start drawn from `seed`, calling `observe` with the world
/// before the first step and after every step.
pub fn run_episode_traced(
    params: &Strombom2014Params,
    seed: u64,
    observe: impl FnMut(&Strombom2014World),
) -> Result<EpisodeOutcome, ParamError> {
    params.validate()?;
    let start = draw_start(
        params,
        &mut stream(derive_seed(seed, "strombom-2014/start")),
    );
    run_episode_from(params, &start, seed, observe)
}

/// One episode from a given start (the distance study's, say), its motion drawn from
/// `seed`; stops at the first step after which the flock is herded, or at the time limit.
pub fn run_episode_from(
    params: &Strombom2014Params,
    start: &Strombom2014Start,
    seed: u64,
    mut observe: impl FnMut(&Strombom2014World),
) -> Result<EpisodeOutcome, ParamError> {
    let mut world = Strombom2014World::new(*params, start)?;
    let mut rng = stream(derive_seed(seed, "strombom-2014/motion"));
    observe(&world);
    let outcome = |world: Strombom2014World, success, steps| EpisodeOutcome {
        success,
        steps,
        agents: world.agents,
        shepherd: world.shepherd,
    };
    for t in 1..=params.max_steps {
        world.step(&mut rng);
        observe(&world);
        if world.herded() {
            return Ok(outcome(world, true, t));
        }
    }
    Ok(outcome(world, false, params.max_steps))
}
