//! Push policies from Python: a trained `policy.bin` (a `push-train` cell's, format of
//! `shepherd_learn::policy_bytes`) acting greedily, or the built-in scripted pusher
//! (Strömbom's pushing behaviour: walk to one unit behind P_a, away from P_b).

use crate::errors::value_error;
use pyo3::prelude::*;
use shepherd_learn::{PushController, PushView, StrombomPush};
use shepherd_sim::Vec2;

/// A trained push policy (greedy: the actor's mean).
#[pyclass(module = "shepherd._core", name = "PushPolicy")]
#[derive(Clone)]
pub struct PushPolicy {
    pub inner: shepherd_learn::PushPolicy,
}

#[pymethods]
impl PushPolicy {
    /// Reads a policy from the bytes of a `policy.bin`; a corrupt or foreign buffer is a
    /// `ValueError` naming `push_policy` and what is wrong with it.
    #[staticmethod]
    pub fn from_bytes(data: &[u8]) -> PyResult<Self> {
        shepherd_learn::PushPolicy::from_bytes(data)
            .map(|inner| PushPolicy { inner })
            .map_err(|e| value_error("push_policy", e))
    }

    /// The greedy action `(a_x, a_y) ∈ [−1, 1]²` pushing the sheep at `sheep` towards
    /// `target` with the dog at `dog`, in a field of side `side`.
    pub fn act(
        &mut self,
        dog: (f64, f64),
        sheep: (f64, f64),
        target: (f64, f64),
        side: f64,
    ) -> (f64, f64) {
        let view = PushView {
            dog: Vec2::new(dog.0, dog.1),
            sheep: Vec2::new(sheep.0, sheep.1),
            target: Vec2::new(target.0, target.1),
            side,
        };
        let a = self.inner.act(&view);
        (a.x, a.y)
    }

    /// The L the policy was trained in (its state is normalised by it).
    #[getter]
    pub fn trained_side(&self) -> f64 {
        self.inner.meta.layout.scale
    }

    /// The training run's seed.
    #[getter]
    pub fn seed(&self) -> u64 {
        self.inner.meta.seed
    }

    /// Training episodes.
    #[getter]
    pub fn episodes(&self) -> usize {
        self.inner.meta.episodes
    }
}

/// What runs the options of a herding env: a trained policy or the scripted pusher.
#[derive(Clone)]
pub enum Pusher {
    Learned(Box<shepherd_learn::PushPolicy>),
    Scripted(StrombomPush),
}

impl Pusher {
    /// The policy in `data`, or the scripted pusher at the dog's speed `v_dog` (the pusher
    /// `shepherd-bench mode` trains with: one unit behind the sheep).
    pub fn new(data: Option<&[u8]>, v_dog: f64) -> PyResult<Self> {
        Ok(match data {
            Some(bytes) => Pusher::Learned(Box::new(PushPolicy::from_bytes(bytes)?.inner)),
            None => Pusher::Scripted(StrombomPush { offset: 1.0, v_dog }),
        })
    }

    /// The L the pusher's state is normalised by: the policy's training L, or Table 2's 60.
    pub fn trained_side(&self) -> f64 {
        match self {
            Pusher::Learned(p) => p.meta.layout.scale,
            Pusher::Scripted(_) => shepherd_sim::push::PushEnvParams::default().side,
        }
    }
}

impl PushController for Pusher {
    fn act(&mut self, view: &PushView) -> Vec2 {
        match self {
            Pusher::Learned(p) => p.act(view),
            Pusher::Scripted(s) => s.act(view),
        }
    }
}
