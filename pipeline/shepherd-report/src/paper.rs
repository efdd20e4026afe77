//! The paper's numbers (docs/model.md §7; Hussein et al. 2022, §6.1.2 and §6.2.2), the figures every
//! result of ours is held against. Constants, cited; nothing here is computed.

/// One number the paper reports.
#[derive(Debug, Clone, Copy)]
pub struct PaperNumber {
    pub mean: f64,
    /// The paper's SD (it does not say whether over runs or over scenarios).
    pub sd: f64,
    pub source: &'static str,
}

/// Push evaluation, curriculum: success 91.3% (SD 4.8) over 15 × 100 scenarios (§6.1.2).
pub const PUSH_CURRICULUM_SUCCESS: PaperNumber = PaperNumber {
    mean: 91.3,
    sd: 4.8,
    source: "§6.1.2",
};

/// Push evaluation, curriculum: episode length 119.1 steps (SD 58.9) (§6.1.2).
pub const PUSH_CURRICULUM_LENGTH: PaperNumber = PaperNumber {
    mean: 119.1,
    sd: 58.9,
    source: "§6.1.2",
};

/// Push, non-curriculum: no number; "very rare successful episodes", "could not learn"
/// (§6.1.1).
pub const PUSH_NON_CURRICULUM: &str = "could not learn (rare training successes), §6.1.1";

/// Mode evaluation success: curriculum 94.7% (SD 4.04) (§6.2.2).
pub const MODE_CURRICULUM_SUCCESS: PaperNumber = PaperNumber {
    mean: 94.7,
    sd: 4.04,
    source: "§6.2.2",
};

/// Mode evaluation success: non-curriculum 95.9% (SD 2.12) (§6.2.2).
pub const MODE_NON_CURRICULUM_SUCCESS: PaperNumber = PaperNumber {
    mean: 95.9,
    sd: 2.12,
    source: "§6.2.2",
};

/// Mode task time: curriculum 1710.4 steps (SD 581.4) (§6.2.2).
pub const MODE_CURRICULUM_TASK_TIME: PaperNumber = PaperNumber {
    mean: 1710.4,
    sd: 581.4,
    source: "§6.2.2",
};

/// Mode task time: non-curriculum 1710.7 steps (SD 536.4) (§6.2.2).
pub const MODE_NON_CURRICULUM_TASK_TIME: PaperNumber = PaperNumber {
    mean: 1710.7,
    sd: 536.4,
    source: "§6.2.2",
};

/// Share of collect decisions in the first fifth of scenario time, main env, both
/// conditions: "about 60%" (§6.2.2; read off Fig 4, no SD given).
pub const MODE_MAIN_FIRST_INTERVAL_COLLECT: PaperNumber = PaperNumber {
    mean: 60.0,
    sd: f64::NAN,
    source: "§6.2.2 (\"about 60%\")",
};

/// The conclusion's overall figures, which differ from §6.2.2 (docs/model.md §7 notes it).
pub const CONCLUSION_NOTE: &str = "The paper's conclusion quotes 95.6% success and 1017 steps \
overall; §6.2.2, used here, quotes the per-condition figures.";
