//! The optional top view of one evaluation episode (Fig 7).

use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::figures::TrajectoryView;
use crate::input::TrajectoryInput;

/// The top view.
pub struct Trajectory;

impl Study for Trajectory {
    const NAME: &'static str = "trajectory";
    type Findings<'a> = Option<&'a TrajectoryInput>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok(inputs.experiment.trajectory.as_ref())
    }

    fn write(b: &mut Builder<'_>, trajectory: &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, *trajectory)
    }
}

fn write(b: &mut Builder<'_>, trajectory: Option<&TrajectoryInput>) -> Result<(), ReportError> {
    let Some(trajectory) = trajectory else {
        return Ok(());
    };
    b.heading(2, "One evaluation episode from above");
    b.figure(
        &TrajectoryView {
            trajectory: trajectory.clone(),
        },
        "fig7_trajectory",
        format!(
            "Top view of {}: {} sheep in the field [0, {}]², the goal disc (radius {}), each \
             sheep's path from its start (hollow) to its end (filled), and the dog's path from \
             its start (triangle); {} steps, drawn at {} frames.",
            trajectory.title,
            trajectory.sheep.len(),
            crate::world::trim(trajectory.field_size),
            crate::world::trim(trajectory.goal_radius),
            trajectory.steps,
            trajectory.dog.len()
        ),
    )
}
