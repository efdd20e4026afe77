//! The paper's numbers beside ours (docs/model.md §7), with the difference.

use super::mode::ModeAnalysis;
use super::push::PushAnalysis;
use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::evaluation::GroupSummary;
use crate::group::{same_value, Group, Who};
use crate::mode_shares::IntervalShare;
use crate::paper::{self, PaperNumber};
use crate::table::{Table, Value};
use crate::world::World;

const PUSH_ROLE: &str = "default push evaluation";

/// What a learned mode variant is to the paper comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    /// Modes sampled, no drive offset: the paper's protocol.
    Faithful,
    /// Greedy modes, no drive offset.
    Greedy,
    /// A drive offset > 0 (docs/model.md §3's named improvement).
    Improved,
}

impl Role {
    /// The role of a learned group's variant; `None` for an `actions` value the report
    /// does not know.
    pub fn of(g: &Group) -> Option<Role> {
        let offset = g
            .variant
            .get_or_default("options.drive_offset")
            .unwrap_or("0");
        if !same_value(offset, "0") {
            return Some(Role::Improved);
        }
        match g.variant.get_or_default("actions") {
            Some("sample") | None => Some(Role::Faithful),
            Some("greedy") => Some(Role::Greedy),
            Some(_) => None,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Role::Faithful => "faithful (sampled modes, no drive offset)",
            Role::Greedy => "greedy modes (the paper samples)",
            Role::Improved => "improved: drive offset, not in the paper",
        }
    }
}

/// The paper's numbers beside ours.
pub struct Paper;

impl Study for Paper {
    const NAME: &'static str = "paper";
    type Findings<'a> = (&'a PushAnalysis, &'a ModeAnalysis);

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok((inputs.push(), inputs.mode()))
    }

    fn write(b: &mut Builder<'_>, (push, mode): &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, push, mode);
        Ok(())
    }
}

fn write(b: &mut Builder<'_>, push: &PushAnalysis, mode: &ModeAnalysis) {
    b.heading(2, "The paper's numbers beside ours");
    let mut t = Table::new(
        "paper_comparison",
        "Ours against Hussein et al. (2022), docs/model.md §7",
        &[
            "sub-task",
            "group",
            "variant's role",
            "quantity",
            "runs",
            "ours: mean",
            "ours: SD over runs",
            "ours: SD over scenarios",
            "paper: mean",
            "paper: SD",
            "ours − paper",
            "paper's source",
        ],
    )
    .with_note(
        "The paper does not say whether its SDs are over runs or over scenarios, nor whether \
         failed episodes count in its episode length: both readings of ours are shown. \
         A dash in 'ours' means that result is not in this experiment yet. Push rows are the \
         default push evaluation (stage `push-eval`) only. Mode rows: the faithful variant \
         (modes sampled, options.drive_offset = 0) is the paper comparison; greedy modes are \
         shown beside it against the same paper numbers; the improved variant (drive offset \
         > 0) is not in the paper and has no paper number.",
    );
    let find = |summaries: &[GroupSummary], g: &Group, metric: &str| {
        summaries
            .iter()
            .find(|s| &s.group == g && s.metric == metric)
            .cloned()
    };
    let mut row = |sub: &str,
                   g: &Group,
                   role: &str,
                   what: &str,
                   ours: Option<GroupSummary>,
                   theirs: Option<PaperNumber>,
                   note: &str| {
        let (runs, mean, sd, sd_s) = ours.map_or((0, f64::NAN, f64::NAN, f64::NAN), |s| {
            (
                s.runs,
                s.over_runs.mean,
                s.over_runs.sd,
                s.sd_over_scenarios,
            )
        });
        let (pm, psd, src) = theirs.map_or((f64::NAN, f64::NAN, note.to_string()), |p| {
            (p.mean, p.sd, p.source.to_string())
        });
        t.push(vec![
            Value::text(sub),
            Value::text(g.label()),
            Value::text(role),
            Value::text(what),
            Value::Count(runs),
            Value::Num(mean),
            Value::Num(sd),
            Value::Num(sd_s),
            Value::Num(pm),
            Value::Num(psd),
            Value::Num(mean - pm),
            Value::text(src),
        ]);
    };
    let p = &push.summaries;
    // Without a result of ours, the rows still show the paper's numbers.
    let fallback = [Group::CURRICULUM, Group::NON_CURRICULUM];
    let mut push_groups: Vec<&Group> = push.default_groups.iter().collect();
    if push_groups.is_empty() {
        push_groups = fallback.iter().collect();
    }
    for g in push_groups {
        match g.who {
            Who::Curriculum => {
                for (what, metric, theirs) in [
                    ("success (%)", "success", paper::PUSH_CURRICULUM_SUCCESS),
                    (
                        "episode length, all scenarios (steps)",
                        "length",
                        paper::PUSH_CURRICULUM_LENGTH,
                    ),
                    (
                        "episode length, solved scenarios (steps)",
                        "length_solved",
                        paper::PUSH_CURRICULUM_LENGTH,
                    ),
                ] {
                    row(
                        "push",
                        g,
                        PUSH_ROLE,
                        what,
                        find(p, g, metric),
                        Some(theirs),
                        "",
                    );
                }
            }
            Who::NonCurriculum => row(
                "push",
                g,
                PUSH_ROLE,
                "success (%)",
                find(p, g, "success"),
                None,
                paper::PUSH_NON_CURRICULUM,
            ),
            _ => {}
        }
    }
    let main = mode.envs.iter().find(|e| e.env == "main");
    let m: &[GroupSummary] = main.map_or(&[], |e| e.summaries.as_slice());
    let mut learned: Vec<(Role, &Group)> = m
        .iter()
        .map(|s| &s.group)
        .filter(|g| matches!(g.who, Who::Curriculum | Who::NonCurriculum))
        // The paper's numbers are of Table 3's main env; other worlds are not set beside them.
        .filter(|g| World::is_table3_main(g.world))
        .filter_map(|g| Role::of(g).map(|r| (r, g)))
        .collect();
    learned.sort();
    learned.dedup();
    if !learned.iter().any(|(r, _)| *r == Role::Faithful) {
        learned.insert(0, (Role::Faithful, &fallback[1]));
        learned.insert(0, (Role::Faithful, &fallback[0]));
    }
    for (role, g) in learned {
        let (success, time) = match g.who {
            Who::Curriculum => (
                paper::MODE_CURRICULUM_SUCCESS,
                paper::MODE_CURRICULUM_TASK_TIME,
            ),
            _ => (
                paper::MODE_NON_CURRICULUM_SUCCESS,
                paper::MODE_NON_CURRICULUM_TASK_TIME,
            ),
        };
        let theirs = |n: PaperNumber| (role != Role::Improved).then_some(n);
        let note = "not in the paper: options.drive_offset > 0 (docs/model.md §3)";
        for (what, metric, number) in [
            ("success (%)", "success", success),
            ("task time, all scenarios (steps)", "length", time),
            ("task time, solved scenarios (steps)", "length_solved", time),
        ] {
            row(
                "mode, main env",
                g,
                role.label(),
                what,
                find(m, g, metric),
                theirs(number),
                note,
            );
        }
    }
    b.table(t);

    // Fig 4's one quantitative statement: about 60% collect in the first interval (main).
    let mut f = Table::new(
        "paper_comparison_modes",
        "Collect share of decisions in the first fifth of scenario time, main env",
        &[
            "group",
            "ours (%)",
            "paper (%)",
            "ours − paper",
            "paper's source",
        ],
    )
    .with_note(
        "Share of collect among the decisions of the episodes running in the first interval.",
    );
    let theirs = paper::MODE_MAIN_FIRST_INTERVAL_COLLECT;
    for s in mode
        .shares
        .iter()
        .filter(|s| s.env == "main" && s.group.is_learned() && World::is_table3_main(s.group.world))
    {
        let ours = s
            .intervals
            .first()
            .map_or(f64::NAN, IntervalShare::collect_share);
        f.push(vec![
            Value::text(s.group.label()),
            Value::Num(ours),
            Value::Num(theirs.mean),
            Value::Num(ours - theirs.mean),
            Value::text(theirs.source),
        ]);
    }
    if !f.rows.is_empty() {
        b.table(f);
    }
    b.paragraph(paper::CONCLUSION_NOTE);
}
