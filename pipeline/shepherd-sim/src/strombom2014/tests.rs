//! Episodes of the whole model: determinism, pinned bits, refusal of bad input, and the
//! paper's easy corner (n = N − 1) herded.

use super::*;
use crate::nearest::NearestMethod;

/// FNV-1a over the bits of every agent, heading and the shepherd.
fn state_bits(w: &Strombom2014World) -> u64 {
    let words = w
        .agents
        .iter()
        .chain(&w.headings)
        .chain([&w.shepherd])
        .flat_map(|p| [p.x, p.y]);
    words.fold(0xcbf2_9ce4_8422_2325, |h, v| {
        v.to_bits()
            .to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    })
}

/// The state after `steps` steps from the start of `seed`, with a chosen neighbour search.
fn bits_after(p: &Strombom2014Params, seed: u64, steps: u32, method: NearestMethod) -> u64 {
    let start = draw_start(p, &mut stream(derive_seed(seed, "strombom-2014/start")));
    let mut w = Strombom2014World::with_nearest(*p, &start, NearestKernel::new(method)).unwrap();
    let mut rng = stream(derive_seed(seed, "strombom-2014/motion"));
    for _ in 0..steps {
        w.step(&mut rng);
    }
    state_bits(&w)
}

fn table1(n_agents: usize, n_nearest: usize) -> Strombom2014Params {
    Strombom2014Params::preset(Strombom2014Preset::Table1, n_agents, n_nearest)
}

#[test]
fn the_same_seed_gives_the_same_bits() {
    let p = table1(60, 10);
    let a = run_episode(&p, 3).unwrap();
    let b = run_episode(&p, 3).unwrap();
    assert_eq!(a, b);
    assert_ne!(
        bits_after(&p, 3, 200, NearestMethod::Auto),
        bits_after(&p, 4, 200, NearestMethod::Auto)
    );
    // The neighbour search is a choice of speed alone.
    let p = table1(200, 12);
    let auto = bits_after(&p, 9, 300, NearestMethod::Auto);
    assert_eq!(auto, bits_after(&p, 9, 300, NearestMethod::Grid));
    assert_eq!(auto, bits_after(&p, 9, 300, NearestMethod::Selection));
}

/// This model's reference bits: a change to the agent or shepherd rule, a draw or the
/// neighbour order must show here (and bump `RESULTS_VERSION` once results use it). The
/// first episode takes the n = N − 1 total, the second the grid, the third the selection,
/// the fourth every non-default reading.
#[test]
fn a_seeded_strombom_2014_episode_keeps_its_bits() {
    let steps = 400;
    assert_eq!(
        bits_after(&table1(50, 49), 2014, steps, NearestMethod::Auto),
        0x8abf_e2cd_1879_4762
    );
    assert_eq!(
        bits_after(&table1(150, 10), 2014, steps, NearestMethod::Auto),
        0x9c01_60e3_9abc_0b50
    );
    assert_eq!(
        bits_after(&table1(40, 20), 2014, steps, NearestMethod::Auto),
        0x76e6_cfc5_fa91_ade1
    );
    let other = Strombom2014Params {
        success: SuccessCriterion::EveryAgent,
        grazing_step: GrazingStep::Inertial,
        grazing_repulsion: GrazingRepulsion::WhenGrazing,
        standing_heading: StandingHeading::Clear,
        update_order: UpdateOrder::AgentsFirst,
        ..Strombom2014Params::preset(Strombom2014Preset::Fig3Rs45, 30, 5)
    };
    assert_eq!(
        bits_after(&other, 2014, steps, NearestMethod::Auto),
        0xd74f_bae3_3bf8_cd76
    );
}

#[test]
fn the_start_is_the_papers() {
    let p = table1(100, 99);
    let s = draw_start(&p, &mut stream(5));
    assert!(s
        .agents
        .iter()
        .all(|a| (75.0..=150.0).contains(&a.x) && (75.0..=150.0).contains(&a.y)));
    assert!((0.0..=75.0).contains(&s.shepherd.x) && (0.0..=75.0).contains(&s.shepherd.y));
    assert!(s.headings.iter().all(|h| (h.norm() - 1.0).abs() < 1e-12));
    assert_eq!(s.target, Vec2::ZERO);
}

#[test]
fn bad_input_is_refused_naming_the_key() {
    let p = Strombom2014Params {
        n_nearest: 50,
        ..table1(50, 49)
    };
    assert_eq!(
        run_episode(&p, 0).unwrap_err().parameter,
        "strombom_2014.n_nearest"
    );
    let p = Strombom2014Params {
        r_s: 0.0,
        ..table1(50, 49)
    };
    assert_eq!(
        run_episode(&p, 0).unwrap_err().parameter,
        "strombom_2014.r_s"
    );
    let start = draw_start(&table1(10, 9), &mut stream(0));
    let e = Strombom2014World::new(table1(11, 9), &start).unwrap_err();
    assert_eq!(e.parameter, "strombom_2014.n_agents");
}

#[test]
fn unknown_options_and_keys_are_refused() {
    use serde::de::value::{Error, MapDeserializer, StrDeserializer};
    use serde::de::IntoDeserializer;
    use serde::Deserialize;
    let option = |s: &'static str| -> StrDeserializer<'static, Error> { s.into_deserializer() };
    assert_eq!(
        SuccessCriterion::deserialize(option("every-agent")),
        Ok(SuccessCriterion::EveryAgent)
    );
    assert!(SuccessCriterion::deserialize(option("all")).is_err());
    assert!(GrazingStep::deserialize(option("random")).is_err());
    assert!(GrazingRepulsion::deserialize(option("sometimes")).is_err());
    assert!(StandingHeading::deserialize(option("reset")).is_err());
    assert!(UpdateOrder::deserialize(option("sheep-first")).is_err());
    assert!(Strombom2014Preset::deserialize(option("table-2")).is_err());
    let map = |k: &'static str| MapDeserializer::<_, Error>::new(std::iter::once((k, 60.0f64)));
    let p = Strombom2014Params::deserialize(map("r_s")).unwrap();
    assert_eq!(p.r_s, 60.0);
    let e = Strombom2014Params::deserialize(map("r_dog")).unwrap_err();
    assert!(e.to_string().contains("r_dog"), "{e}");
}

/// The paper's easy corner: with every agent attracted to the whole flock, herding
/// should succeed in most of 20 episodes within 8,000 steps (threshold set before any run).
#[test]
fn most_episodes_succeed_at_n_50_and_n_49() {
    let p = table1(50, 49);
    let outcomes: Vec<EpisodeOutcome> = (0..20).map(|s| run_episode(&p, s).unwrap()).collect();
    let wins = outcomes.iter().filter(|o| o.success).count();
    let steps: Vec<u32> = outcomes.iter().map(|o| o.steps).collect();
    assert!(wins > 10, "{wins} of 20 herded; steps {steps:?}");
}

#[test]
fn the_distance_start_is_a_collected_flock_at_distance_l() {
    let p = table1(46, 45);
    for l in [10.0, 120.0, 500.0] {
        let s = draw_start_at_distance(&p, l, &mut stream(7));
        let centre = Vec2::new(1.0, 1.0) * (l / std::f64::consts::SQRT_2);
        assert!((centre.norm() - l).abs() < 1e-9);
        let f = p.collected_radius();
        assert!(s.agents.iter().all(|a| a.distance(centre) <= f + 1e-9));
        let behind = f + 2.0 * 46f64.sqrt();
        assert!((s.shepherd.distance(centre) - behind).abs() < 1e-9);
        assert!(s.headings.iter().all(|h| (h.norm() - 1.0).abs() < 1e-12));
        assert_eq!((s.agents.len(), s.target), (46, Vec2::ZERO));
    }
}
