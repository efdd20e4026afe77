//! The shepherding world of Hussein et al., "Autonomous Swarm Shepherding Using
//! Curriculum-Based Reinforcement Learning" (AAMAS 2022), as `docs/model.md` describes it.
//!
//! Pure and deterministic: no I/O, no threads, every random draw from a caller-supplied
//! `rand_chacha` stream. The one thing read from outside is the environment variable
//! `SHEPHERD_SIMD`, once, which picks the SIMD path of Eq. 2's pair sweep ([`simd`]); every
//! path gives the same bits. Where each equation lives:
//!
//! | paper | item |
//! |---|---|
//! | Eq. 1 (success) | [`herding::all_in_goal`] |
//! | Eq. 2 (sheep) | [`sheep::reference_sheep_step`] (as written), [`sheep::SheepKernel::step`] (fast) |
//! | Eq. 3 (push state) | [`push::push_state`] |
//! | Eq. 4 (push done) | [`push::push_reached`] |
//! | Eq. 5 (mode state) | [`mode_state::mode_state`] |
//! | Eq. 6 (normalised reward) | [`push::normalized_reward`] |
//! | Table 1 | [`params::SheepParams::preset`] |
//! | Table 2, Algorithm 1 | [`push::PushEnvParams`], [`curriculum::Algorithm1Curriculum`] |
//! | Table 3 | [`herding::HerdingEnvParams::preset`] |
//! | start layouts (square, groups, scattered) | [`start::StartLayout`] |
//! | clusters, LCCM, GCM, π* | [`clusters::FlockKernel::analyse`] |
//! | Strömbom baseline | [`strombom::StrombomDog`] |
//! | Strömbom et al. (2014)'s own agents and shepherd | [`strombom2014`] |
//! | the sheep model of a world (`sheep.model`) | [`params::SheepModel`] |

pub mod clusters;
pub mod curriculum;
pub mod error;
pub mod evaluate;
pub mod field;
mod flock;
pub mod geometry;
pub mod herding;
pub mod mode_state;
pub mod nearest;
pub mod neighbours;
pub mod params;
pub mod push;
pub mod sheep;
pub mod simd;
pub mod start;
pub mod streams;
pub mod strombom;
pub mod strombom2014;
pub mod world;

pub use error::ParamError;

/// The version of the simulator's results: bumped with any change that alters a
/// trajectory's bits (the summation order of Eq. 2, a draw, a rule). The runner puts it
/// into every simulating cell's config hash, so such a change recomputes them. Version 2:
/// the eight-lane summation order of the Eq. 2 sweep; 3: a gathered flock's cohesion from
/// one total (`sheep::centroid`).
pub const RESULTS_VERSION: u32 = 3;
pub use geometry::Vec2;
