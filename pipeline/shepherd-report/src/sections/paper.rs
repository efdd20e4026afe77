//! The paper's numbers beside ours (SPEC §7), with the difference.

use super::mode::ModeAnalysis;
use super::push::PushAnalysis;
use super::Builder;
use crate::evaluation::GroupSummary;
use crate::group::Group;
use crate::paper::{self, PaperNumber};
use crate::table::{Table, Value};

pub fn write(b: &mut Builder<'_>, push: &PushAnalysis, mode: &ModeAnalysis) {
    b.heading(2, "The paper's numbers beside ours");
    let mut t = Table::new(
        "paper_comparison",
        "Ours against Hussein et al. (2022), SPEC §7",
        &[
            "sub-task",
            "group",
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
         A dash in 'ours' means that result is not in this experiment yet.",
    );
    let find = |summaries: &[GroupSummary], g: &Group, metric: &str| {
        summaries
            .iter()
            .find(|s| &s.group == g && s.metric == metric)
            .cloned()
    };
    let mut row = |sub: &str,
                   g: &Group,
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
    let c = Group::Curriculum;
    let n = Group::NonCurriculum;
    row(
        "push",
        &c,
        "success (%)",
        find(p, &c, "success"),
        Some(paper::PUSH_CURRICULUM_SUCCESS),
        "",
    );
    row(
        "push",
        &c,
        "episode length, all scenarios (steps)",
        find(p, &c, "length"),
        Some(paper::PUSH_CURRICULUM_LENGTH),
        "",
    );
    row(
        "push",
        &c,
        "episode length, solved scenarios (steps)",
        find(p, &c, "length_solved"),
        Some(paper::PUSH_CURRICULUM_LENGTH),
        "",
    );
    row(
        "push",
        &n,
        "success (%)",
        find(p, &n, "success"),
        None,
        paper::PUSH_NON_CURRICULUM,
    );
    let main = mode.envs.iter().find(|e| e.env == "main");
    let m: &[GroupSummary] = main.map_or(&[], |e| e.summaries.as_slice());
    for (g, success, time) in [
        (
            &c,
            paper::MODE_CURRICULUM_SUCCESS,
            paper::MODE_CURRICULUM_TASK_TIME,
        ),
        (
            &n,
            paper::MODE_NON_CURRICULUM_SUCCESS,
            paper::MODE_NON_CURRICULUM_TASK_TIME,
        ),
    ] {
        row(
            "mode, main env",
            g,
            "success (%)",
            find(m, g, "success"),
            Some(success),
            "",
        );
        row(
            "mode, main env",
            g,
            "task time, all scenarios (steps)",
            find(m, g, "length"),
            Some(time),
            "",
        );
        row(
            "mode, main env",
            g,
            "task time, solved scenarios (steps)",
            find(m, g, "length_solved"),
            Some(time),
            "",
        );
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
    for s in mode.shares.iter().filter(|s| s.env == "main") {
        let ours = s.intervals.first().map_or(f64::NAN, |i| {
            let total = i.collect + i.drive;
            if total > 0.0 {
                100.0 * i.collect / total
            } else {
                f64::NAN
            }
        });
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
