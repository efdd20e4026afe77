//! The sheep models a [`crate::world::World`] steps, behind one `step`: Hussein et al.'s
//! Eq. 2 (the default) or Strömbom et al. (2014)'s agents (`sheep.model = "strombom-2014"`,
//! docs/model.md §9), so the herding env, its options, the learners and the Strömbom dog
//! run over either without knowing which.
//!
//! Strömbom's agents carry a heading and draw noise. Their stream is seeded by the start
//! itself (the positions' bits, [`motion_seed`]): an episode stays a function of its
//! scenario, whatever ran before it, and the Eq. 2 path draws nothing, so its results keep
//! their bits.

use crate::field::Field;
use crate::geometry::Vec2;
use crate::params::{SheepModel, SheepParams};
use crate::sheep::SheepKernel;
use crate::streams::{derive_seed, stream, Stream};
use crate::strombom2014::agents::{random_unit, AgentKernel};
use crate::strombom2014::Strombom2014Params;

/// The state a sheep model keeps between steps. The Eq. 2 kernel, the hot path of every
/// paper result, stays inline; Strömbom's larger state is boxed.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub(crate) enum Flock {
    Eq2(SheepKernel),
    Strombom2014(Box<Agents>),
}

/// Strömbom's agents: their parameters, headings, motion stream and buffers.
#[derive(Debug, Clone)]
pub(crate) struct Agents {
    params: Strombom2014Params,
    headings: Vec<Vec2>,
    rng: Stream,
    kernel: AgentKernel,
}

impl Flock {
    /// The model `params` names, for a flock of `n_sheep`.
    pub(crate) fn new(params: &SheepParams, n_sheep: usize) -> Flock {
        match params.model {
            SheepModel::Eq2 => Flock::Eq2(SheepKernel::new()),
            SheepModel::Strombom2014 => Flock::Strombom2014(Box::new(Agents {
                params: params.agent_params(n_sheep),
                headings: Vec::new(),
                rng: stream(0),
                kernel: AgentKernel::default(),
            })),
        }
    }

    /// A new start (a flock of the size given to [`Flock::new`]): Strömbom's agents take
    /// random headings from a stream seeded by it.
    pub(crate) fn place(&mut self, sheep: &[Vec2], dog: Vec2) {
        if let Flock::Strombom2014(a) = self {
            debug_assert_eq!(sheep.len(), a.params.n_agents, "a flock keeps its size");
            a.rng = stream(motion_seed(sheep, dog));
            a.headings.clear();
            let rng = &mut a.rng;
            a.headings
                .extend((0..sheep.len()).map(|_| random_unit(rng)));
        }
    }

    /// Every sheep's move against the dog at `dog` (which has already moved).
    pub(crate) fn step(
        &mut self,
        params: &SheepParams,
        field: &Field,
        sheep: &mut [Vec2],
        dog: Vec2,
    ) {
        match self {
            Flock::Eq2(kernel) => kernel.step(params, field, sheep, dog),
            Flock::Strombom2014(a) => {
                a.kernel
                    .step(&a.params, sheep, &mut a.headings, dog, &mut a.rng);
                // The field's walls hold the agents as they hold Eq. 2 sheep; an agent's
                // heading stays the one its rule computed, so one pressed against a wall
                // keeps heading into it until attraction, repulsion or noise turn it.
                for p in sheep.iter_mut() {
                    *p = field.clamp(*p);
                }
            }
        }
    }
}

/// The motion stream's seed for a start: an FNV-style hash over the positions' 64-bit
/// words (FNV-1a's constants, a word at a time), then [`derive_seed`]. Equal starts give
/// equal streams.
pub(crate) fn motion_seed(sheep: &[Vec2], dog: Vec2) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in sheep.iter().chain(std::iter::once(&dog)) {
        for bits in [p.x.to_bits(), p.y.to_bits()] {
            h ^= bits;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    derive_seed(h, "strombom-2014/herding-motion")
}

#[cfg(test)]
mod tests {
    use crate::geometry::Vec2;
    use crate::herding::{draw_herding_scenario, HerdingEnv, HerdingEnvParams, HerdingPreset};
    use crate::params::{NeighbourCount, SheepParams};
    use crate::streams::stream;

    fn env(n_nearest: usize) -> (HerdingEnv, crate::herding::HerdingScenario) {
        let p = HerdingEnvParams::preset(HerdingPreset::Main);
        let s = draw_herding_scenario(&p, &mut stream(7));
        let env = HerdingEnv::new(
            p,
            SheepParams::strombom_2014(NeighbourCount::Count(n_nearest)),
            &s,
        )
        .unwrap();
        (env, s)
    }

    /// FNV-1a over the positions' bits after `steps` steps of a fixed dog circling the field.
    fn bits_after(env: &mut HerdingEnv, steps: u32) -> u64 {
        for t in 0..steps {
            let a = f64::from(t) * 0.05;
            env.step(Vec2::new(a.cos(), a.sin()));
        }
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for p in env.world.sheep.iter().chain([&env.world.dog]) {
            for b in [p.x.to_bits(), p.y.to_bits()] {
                h ^= b;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        h
    }

    /// Pinned: a change here changes every result over Strömbom's agents. (Their update
    /// has no SIMD path; `SHEPHERD_SIMD=portable` gave the same values when they were
    /// pinned.)
    #[test]
    fn a_strombom_2014_herding_episode_keeps_its_bits() {
        let (mut e, _) = env(49);
        assert_eq!(bits_after(&mut e, 500), 0xe372_29d4_2482_bc92);
        let (mut e, _) = env(10);
        assert_eq!(bits_after(&mut e, 500), 0x4aee_a391_fc1d_1b1f);
    }

    #[test]
    fn an_episode_is_a_function_of_its_scenario_whatever_ran_before() {
        let (mut e, s) = env(20);
        let first = bits_after(&mut e, 300);
        let other = draw_herding_scenario(&e.params, &mut stream(8));
        e.reset(&other);
        let in_between = bits_after(&mut e, 123);
        e.reset(&s);
        assert_eq!(bits_after(&mut e, 300), first);
        assert_ne!(in_between, first);
    }

    #[test]
    fn agents_stay_in_the_field_and_step_at_most_delta() {
        let (mut e, _) = env(5);
        let (field, delta) = (e.world.field, e.world.params.v_sheep);
        // The dog sweeps the flock into the walls and corners.
        for t in 0..2_000u32 {
            let before = e.world.sheep.clone();
            let a = if (t / 200) % 2 == 0 {
                Vec2::new(1.0, 1.0)
            } else {
                Vec2::new(-1.0, 0.3)
            };
            e.step(a);
            for (p, q) in e.world.sheep.iter().zip(&before) {
                assert!(p.is_finite() && field.contains(*p));
                assert!(p.distance(*q) <= delta + 1e-9);
            }
        }
    }

    #[test]
    fn the_flock_needs_a_neighbour_count_below_n() {
        let p = HerdingEnvParams::preset(HerdingPreset::Main);
        let s = draw_herding_scenario(&p, &mut stream(1));
        for n in [0, 50, 51] {
            let e = HerdingEnv::new(p, SheepParams::strombom_2014(NeighbourCount::Count(n)), &s)
                .unwrap_err();
            assert_eq!(e.parameter, "sheep.n_nearest", "{e}");
            assert!(e.to_string().contains("N - 1 = 49"), "{e}");
        }
        // "all" is N − 1 in each env: the simplified env's 15 sheep and the main env's 50.
        let all = SheepParams::strombom_2014(NeighbourCount::All);
        HerdingEnv::new(p, all, &s).unwrap();
        let simplified = HerdingEnvParams::preset(HerdingPreset::Simplified);
        let s = draw_herding_scenario(&simplified, &mut stream(1));
        HerdingEnv::new(simplified, all, &s).unwrap();
        let one = HerdingEnvParams {
            n_sheep: 1,
            ..simplified
        };
        let s = draw_herding_scenario(&one, &mut stream(1));
        let e = HerdingEnv::new(one, all, &s).unwrap_err();
        assert!(e.to_string().contains("N - 1 = 0"), "{e}");
        // Eq. 2's rule for the dog's range does not apply: the agents graze beyond it.
        let s = draw_herding_scenario(&p, &mut stream(1));
        let respond = SheepParams {
            respond: crate::params::Respond::DogInRange,
            ..all
        };
        let e = HerdingEnv::new(p, respond, &s).unwrap_err();
        assert_eq!(e.parameter, "sheep.respond", "{e}");
    }
}
