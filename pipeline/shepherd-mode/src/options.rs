//! The two options of the semi-MDP (docs/model.md §3). `collect` pushes π* (the sheep furthest from
//! the GCM) towards the LCCM; `drive` pushes the LCCM to the goal. A trained pushing
//! policy produces every low-level step. An option ends when Eq. 4 holds
//! (`‖P_a − P_b‖ < R_G`), after τ_max steps, or when the episode ends (success or the step
//! budget).

pub use crate::decision::Held;
use serde::{Deserialize, Serialize};
use shepherd_learn::{PushController, PushView};
use shepherd_sim::clusters::{centroid, Flock, FlockKernel};
use shepherd_sim::error::non_negative;
use shepherd_sim::herding::HerdingEnv;
use shepherd_sim::push::push_reached;
use shepherd_sim::{ParamError, Vec2};

/// A high-level action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    Collect,
    Drive,
}

impl Mode {
    pub const ALL: [Mode; 2] = [Mode::Collect, Mode::Drive];

    pub fn index(self) -> usize {
        match self {
            Mode::Collect => 0,
            Mode::Drive => 1,
        }
    }

    pub fn from_index(i: usize) -> Mode {
        Mode::ALL[i]
    }

    pub fn name(self) -> &'static str {
        match self {
            Mode::Collect => "collect",
            Mode::Drive => "drive",
        }
    }
}

/// How an option follows the flock while it runs.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Retarget {
    /// π* and the members of the largest cluster are fixed when the option starts; their
    /// positions are tracked every step.
    #[default]
    OptionStart,
    /// π*, the clusters and the LCCM are recomputed every step.
    EveryStep,
}

/// Which L the pushing policy's state is normalised by.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PushNormalisation {
    /// The L the push policy was trained with (its features clip what lies beyond).
    #[default]
    TrainedL,
    /// The current environment's L, as Eq. 3 reads literally.
    EnvL,
}

/// Who P_a and P_b are during one option.
#[derive(Debug, Clone, PartialEq)]
pub struct OptionTargets {
    pub mode: Mode,
    /// π* at the option's start.
    furthest: usize,
    /// The largest cluster's members at the option's start.
    members: Vec<usize>,
}

impl OptionTargets {
    pub fn at_start(mode: Mode, flock: &Flock) -> Self {
        OptionTargets::at_start_in(mode, flock, Vec::new())
    }

    /// [`Self::at_start`] with the members in the buffer `members` (its contents
    /// replaced), so an option's start allocates nothing (allocating and freeing showed in mode
    /// training's profile).
    fn at_start_in(mode: Mode, flock: &Flock, mut members: Vec<usize>) -> Self {
        flock.largest_members_into(&mut members);
        OptionTargets {
            mode,
            furthest: flock.furthest,
            members,
        }
    }

    /// (P_a, P_b) for the current positions of the tracked sheep.
    pub fn points(&self, sheep: &[Vec2], goal: Vec2) -> (Vec2, Vec2) {
        let lccm = centroid(self.members.iter().map(|&i| sheep[i]));
        match self.mode {
            Mode::Collect => (sheep[self.furthest], lccm),
            Mode::Drive => (lccm, goal),
        }
    }
}

/// (P_a, P_b) of `mode` from a fresh flock analysis.
pub fn points_now(mode: Mode, flock: &Flock, sheep: &[Vec2], goal: Vec2) -> (Vec2, Vec2) {
    match mode {
        Mode::Collect => (sheep[flock.furthest], flock.lccm),
        Mode::Drive => (flock.lccm, goal),
    }
}

/// The option settings (docs/model.md, Options).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptionConfig {
    /// `"option-start"` (default) or `"every-step"`.
    pub retarget: Retarget,
    /// `"trained-l"` (default) or `"env-l"`.
    pub push_normalisation: PushNormalisation,
    /// Not in the paper: `k > 0` shows the drive option's pushing policy "the sheep" at
    /// `k·√n` behind the LCCM (away from the goal, n = the tracked cluster's size) instead
    /// of at the LCCM, so a policy trained to stand about one unit behind one sheep stands
    /// behind the flock rather than inside it, as the Strömbom dog drives from `r_a·√N`
    /// behind the GCM. Termination (Eq. 4) still uses the LCCM. Default 0: the paper's option (docs/model.md, Options).
    pub drive_offset: f64,
    /// `"run"` (default: docs/model.md §3) or `"refuse"`: what a chosen option whose Eq. 4 already
    /// holds does ([`Held`]). A rule of the decision, not of the world a policy learns in:
    /// an evaluation may set it differently from its training.
    #[serde(skip_serializing_if = "Held::is_run")]
    #[cfg_attr(feature = "schema", schemars(extend("default" = "run")))]
    pub held: Held,
}

impl Default for OptionConfig {
    fn default() -> Self {
        OptionConfig {
            retarget: Retarget::OptionStart,
            push_normalisation: PushNormalisation::TrainedL,
            drive_offset: 0.0,
            held: Held::Run,
        }
    }
}

impl OptionConfig {
    /// Rejects a negative or non-finite `drive_offset`, naming it.
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("options.drive_offset", self.drive_offset)
    }

    /// Where the pushing policy is shown the pushed point `a` (target `b`) of `mode`, with
    /// `cluster_size` sheep in the driven cluster: see [`Self::drive_offset`].
    pub fn shown_point(&self, mode: Mode, a: Vec2, b: Vec2, cluster_size: usize) -> Vec2 {
        match mode {
            Mode::Drive if self.drive_offset > 0.0 => {
                a + (a - b).unit_or_zero() * (self.drive_offset * (cluster_size as f64).sqrt())
            }
            _ => a,
        }
    }
}

/// How one option ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OptionOutcome {
    pub mode: Mode,
    /// The episode step at which the option started.
    pub start_step: u32,
    /// Steps the option took (1 ..= τ_max).
    pub tau: u32,
    /// Eq. 4 held for the option's P_a, P_b when it ended.
    pub reached: bool,
    /// Eq. 4 already held when the option started: it is over after its one step.
    pub held_at_start: bool,
    /// The chooser's mode was refused (`held = "refuse"`): `mode` is the other one.
    pub refused: bool,
    /// Eq. 1 held: the episode is won.
    pub success: bool,
}

/// Reusable buffers for running options.
#[derive(Debug, Default, Clone)]
pub struct OptionRunner {
    kernel: FlockKernel,
    flock: Flock,
    /// The buffer of the running option's [`OptionTargets::members`].
    members: Vec<usize>,
}

impl OptionRunner {
    /// The flock analysis of the current positions (also what Eq. 5 needs).
    pub fn analyse(&mut self, env: &HerdingEnv) -> &Flock {
        self.kernel.analyse(
            &env.world.sheep,
            env.world.params.r_cohesion,
            &mut self.flock,
        );
        &self.flock
    }

    pub fn flock(&self) -> &Flock {
        &self.flock
    }

    /// The option's P_a, P_b for the current positions: from the sheep tracked since its
    /// start, or (`every-step`) from a fresh flock analysis.
    fn tracked_points(
        &mut self,
        targets: &OptionTargets,
        retarget: Retarget,
        env: &HerdingEnv,
        goal: Vec2,
    ) -> (Vec2, Vec2) {
        match retarget {
            Retarget::OptionStart => targets.points(&env.world.sheep, goal),
            Retarget::EveryStep => {
                self.analyse(env);
                points_now(targets.mode, &self.flock, &env.world.sheep, goal)
            }
        }
    }

    /// Runs `mode` from the current state (whose flock must be in [`Self::flock`], fresh),
    /// for at most `tau_max` steps and never past `env.params.step_limit()`. `push_scale`
    /// is the policy's training L (for [`PushNormalisation::EnvL`]). `observe` sees every
    /// step: the env after it, the action, the option's P_a, P_b and its steps so far.
    #[allow(clippy::too_many_arguments)]
    pub fn run_option(
        &mut self,
        env: &mut HerdingEnv,
        push: &mut impl PushController,
        mode: Mode,
        config: &OptionConfig,
        push_scale: f64,
        tau_max: u32,
        mut observe: impl FnMut(&HerdingEnv, Vec2, Vec2, Vec2, u32),
    ) -> OptionOutcome {
        let targets =
            OptionTargets::at_start_in(mode, &self.flock, std::mem::take(&mut self.members));
        let start_step = env.steps;
        let limit = env.params.step_limit();
        let goal = env.goal.centre;
        // EnvL: the policy sees every offset from P_b scaled by L_train / L_env, i.e. the
        // state divided by the env's L instead of its own.
        let scale = match config.push_normalisation {
            PushNormalisation::TrainedL => 1.0,
            PushNormalisation::EnvL => push_scale / env.params.side,
        };
        let (a, b) = targets.points(&env.world.sheep, goal);
        let held_at_start = push_reached(a, b, env.params.goal_radius);
        let (mut tau, mut reached, mut success) = (0, false, false);
        // P_a, P_b of the current positions once a step has computed them (the next step
        // starts from the same positions, so it takes them instead of computing them again).
        let mut current = None;
        while tau < tau_max && env.steps < limit {
            let (a, b) = match current {
                Some(points) => points,
                None => self.tracked_points(&targets, config.retarget, env, goal),
            };
            let cluster_size = match config.retarget {
                Retarget::OptionStart => targets.members.len(),
                Retarget::EveryStep => {
                    self.flock.cluster_sizes[self.flock.largest as usize] as usize
                }
            };
            let a = config.shown_point(mode, a, b, cluster_size);
            let view = PushView {
                dog: b + (env.world.dog - b) * scale,
                sheep: b + (a - b) * scale,
                target: b,
                side: env.params.side,
            };
            let action = push.act(&view);
            success = env.step(action);
            tau += 1;
            let (a, b) = self.tracked_points(&targets, config.retarget, env, goal);
            observe(env, action, a, b, tau);
            reached = push_reached(a, b, env.params.goal_radius);
            current = Some((a, b));
            if success || reached {
                break;
            }
        }
        self.members = targets.members;
        OptionOutcome {
            mode,
            start_step,
            tau,
            reached,
            held_at_start,
            refused: false,
            success,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shepherd_learn::StrombomPush;
    use shepherd_sim::herding::{Goal, HerdingEnvParams, HerdingPreset, HerdingScenario};
    use shepherd_sim::params::{SheepParams, SheepPreset};

    fn env_with(sheep: Vec<Vec2>, dog: Vec2, goal: Vec2, tau_max: u32) -> HerdingEnv {
        let p = HerdingEnvParams {
            n_sheep: sheep.len(),
            tau_max,
            ..HerdingEnvParams::preset(HerdingPreset::Simplified)
        };
        let s = HerdingScenario {
            sheep,
            dog,
            goal: Goal {
                centre: goal,
                radius: p.goal_radius,
            },
        };
        // Reading A's R_Λ = 5, so the clusters of these hand-made flocks are the ones drawn.
        HerdingEnv::new(p, SheepParams::preset(SheepPreset::Paper45_5), &s).unwrap()
    }

    fn push() -> StrombomPush {
        StrombomPush {
            offset: 1.0,
            v_dog: 1.5,
        }
    }

    #[test]
    fn option_stops_at_tau_max() {
        // A lone sheep far from the goal: drive cannot reach Eq. 4 in 3 steps.
        let mut env = env_with(
            vec![Vec2::new(10.0, 10.0)],
            Vec2::new(40.0, 40.0),
            Vec2::new(40.0, 10.0),
            3,
        );
        let mut runner = OptionRunner::default();
        runner.analyse(&env);
        let mut steps = 0;
        let out = runner.run_option(
            &mut env,
            &mut push(),
            Mode::Drive,
            &OptionConfig::default(),
            60.0,
            3,
            |_, _, _, _, _| steps += 1,
        );
        assert_eq!(
            (out.tau, out.reached, out.success, steps),
            (3, false, false, 3)
        );
        assert_eq!(env.steps, 3);
    }

    #[test]
    fn option_stops_at_eq4() {
        // Collect: the straggler (π*) is 9 from the cluster's centre (R_G = 8.7); one push
        // from right behind it brings it within R_G.
        let cluster = [
            Vec2::new(20.0, 20.0),
            Vec2::new(20.5, 20.0),
            Vec2::new(20.0, 20.5),
        ];
        let mut sheep = cluster.to_vec();
        sheep.push(Vec2::new(29.4, 20.2));
        let mut env = env_with(sheep, Vec2::new(30.6, 20.2), Vec2::new(45.0, 45.0), 10);
        let mut runner = OptionRunner::default();
        assert_eq!(runner.analyse(&env).furthest, 3);
        let out = runner.run_option(
            &mut env,
            &mut push(),
            Mode::Collect,
            &OptionConfig::default(),
            60.0,
            10,
            |_, _, _, _, _| {},
        );
        assert!(out.reached && !out.success);
        assert!(out.tau < 10, "took {} steps", out.tau);
    }

    #[test]
    fn option_start_tracks_identities_every_step_recomputes() {
        let flock_sheep = vec![
            Vec2::new(10.0, 10.0),
            Vec2::new(12.0, 10.0),
            Vec2::new(40.0, 40.0),
        ];
        let mut runner = OptionRunner::default();
        let env = env_with(
            flock_sheep.clone(),
            Vec2::new(0.0, 0.0),
            Vec2::new(25.0, 25.0),
            10,
        );
        let flock = runner.analyse(&env).clone();
        let t = OptionTargets::at_start(Mode::Collect, &flock);
        // Move the tracked members: P_b follows them.
        let moved = vec![
            Vec2::new(11.0, 11.0),
            Vec2::new(13.0, 11.0),
            Vec2::new(40.0, 40.0),
        ];
        let (a, b) = t.points(&moved, Vec2::ZERO);
        assert_eq!(a, Vec2::new(40.0, 40.0));
        assert!((b - Vec2::new(12.0, 11.0)).norm() < 1e-12);
    }

    #[test]
    fn drive_offset_shows_a_point_behind_the_flock_and_only_for_drive() {
        let (lccm, goal) = (Vec2::new(10.0, 0.0), Vec2::new(30.0, 0.0));
        let spec = OptionConfig::default();
        assert_eq!(spec.shown_point(Mode::Drive, lccm, goal, 16), lccm);
        let offset = OptionConfig {
            drive_offset: 0.5,
            ..spec
        };
        // 0.5·√16 = 2 units behind the LCCM, away from the goal.
        assert_eq!(
            offset.shown_point(Mode::Drive, lccm, goal, 16),
            Vec2::new(8.0, 0.0)
        );
        assert_eq!(offset.shown_point(Mode::Collect, lccm, goal, 16), lccm);
        offset.validate().unwrap();
        let bad = OptionConfig {
            drive_offset: -1.0,
            ..spec
        };
        assert_eq!(
            bad.validate().unwrap_err().parameter,
            "options.drive_offset"
        );
    }
}
