//! Learning-curve checkpoints: during a training run, every K episodes the frozen current
//! policy is scored on a fixed set of evaluation scenarios (one seed each). A checkpoint
//! reads the learner and never writes it, and draws only from the scenarios' own streams,
//! so a run trains to the same bytes with checkpoints or without.

/// When and on which scenarios a training run scores its policy.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Checkpoints {
    /// K: score after every K-th episode (0 = never, the default).
    pub every: usize,
    /// The evaluation scenarios' seeds, the same at every checkpoint.
    pub seeds: Vec<u64>,
}

impl Checkpoints {
    /// No checkpoints: a plain training run.
    pub fn off() -> Self {
        Checkpoints::default()
    }

    /// Whether the policy after `done` of `budget` training episodes is scored: the
    /// untrained policy (0), every K-th, and the final one.
    pub fn due(&self, done: usize, budget: usize) -> bool {
        self.every > 0
            && !self.seeds.is_empty()
            && (done.is_multiple_of(self.every) || done == budget)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_fall_on_multiples_of_k_and_the_end() {
        let c = Checkpoints {
            every: 4,
            seeds: vec![1],
        };
        let due: Vec<usize> = (0..=10).filter(|&e| c.due(e, 10)).collect();
        assert_eq!(due, [0, 4, 8, 10]);
        assert!(!Checkpoints::off().due(0, 10));
        let no_scenarios = Checkpoints {
            every: 4,
            seeds: Vec::new(),
        };
        assert!(!no_scenarios.due(4, 10));
    }
}
