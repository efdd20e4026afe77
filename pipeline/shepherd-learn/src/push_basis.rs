//! What the pushing actor and critic see (docs/model.md §4). Three bases over one [`PushView`]:
//!
//! - `raw-eq3`: tile coding of the paper's state, Eq. 3, with actions in field axes;
//! - `frame`: the same positions expressed in the frame of the sheep→target axis, mirrored
//!   so the dog is always on the left of it: the dog's angle around the sheep (0 = between
//!   sheep and target, π = straight behind), `ln(1 + ‖P_β − P_a‖)` and `‖P_a − P_b‖ / L`.
//!   The action is read in a frame turned the same way (by default along dog→sheep) and
//!   rotated and mirrored back, so one learned behaviour serves every direction. The log
//!   distance gives fine tiles near the sheep, where the dog must be placed to about one
//!   unit, and coarse ones far away, where only the direction matters;
//! - `frame-walls`: `frame` plus two coders of the walls seen in that frame. A sheep pushed
//!   onto a wall can only slide along it (the dog is always inside the field, so the push
//!   never has a component off the wall), so nearly every failure of a wall-blind dog
//!   starts next to a wall;
//! - `frame-walls-normal` (default): `frame-walls` plus a coder of the dog's bearing from
//!   the sheep against the nearest wall's inward normal: a dog coming from inside (bearing
//!   near 0) pushes the sheep onto the wall, one coming along the wall lifts it off
//!   (the README gives what each basis scores).

use crate::approx::{atan2, ln_1p};
use crate::tiles::{TileCoder, TileCoding, TileCodingError};
use serde::{Deserialize, Serialize};
use shepherd_sim::push::push_state;
use shepherd_sim::Vec2;
use std::f64::consts::PI;

/// The positions one pushing decision depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushView {
    /// P_β.
    pub dog: Vec2,
    /// P_a, the sheep (or cluster centre) being pushed.
    pub sheep: Vec2,
    /// P_b, where it is pushed to.
    pub target: Vec2,
    /// L of the field the dog is in (for the walls; the state itself is normalised by the
    /// training field's L, see [`PushFeatureLayout::scale`]).
    pub side: f64,
}

/// Which basis the pushing policy uses.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PushBasisKind {
    /// Tile coding of Eq. 3; actions in field axes (the paper-faithful ablation).
    RawEq3,
    /// The rotation- and mirror-invariant frame of the sheep→target axis (docs/model.md §4).
    Frame,
    /// `frame` plus the `walls` and `dog_walls` coders.
    FrameWalls,
    /// `frame-walls` plus the `wall_frame` coder: the dog seen from the sheep in the frame
    /// of the sheep's nearest wall.
    #[default]
    FrameWallsNormal,
}

/// Which axis a `frame` action is read along.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ActionAxis {
    /// x along the sheep→target axis.
    SheepToTarget,
    /// x from the dog towards the sheep, y around it: "approach" and "circle" are constant
    /// actions across tiles, which suits a piecewise-constant policy.
    #[default]
    DogToSheep,
}

/// How the `walls` and `dog_walls` coders see a distance to a wall.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WallDistance {
    /// In field units.
    Linear,
    /// `ln(1 + d)`: finest next to the wall, where a sheep on it is lost.
    #[default]
    Log,
}

/// The pushing basis, as configured. Only the section named by `kind` is used.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PushBasisConfig {
    /// `"frame-walls-normal"`, `"frame-walls"`, `"frame"` or `"raw-eq3"`.
    pub kind: PushBasisKind,
    /// `frame*`: the axis actions are read along, `"dog-to-sheep"` or `"sheep-to-target"`.
    pub action_axis: ActionAxis,
    /// `frame*`: tiles over (dog angle around the sheep in [0, π], ln(1 + dog–sheep
    /// distance), sheep–target distance / L).
    pub frame: TileCoding,
    /// `frame-walls`: tiles over (dog angle, ln(1 + dog–sheep distance), the angle of the
    /// outward normal of the sheep's nearest wall in the frame in [−π, π], the sheep's
    /// distance to that wall).
    pub walls: TileCoding,
    /// `frame-walls`: tiles over (dog angle, the same wall angle, the sheep's distance to
    /// that wall, the dog's distance to it): whether the dog is between sheep and wall.
    pub dog_walls: TileCoding,
    /// `frame-walls-normal`: tiles over (the dog's angle around the sheep measured from the
    /// wall's inward normal, signed in the mirrored frame, in [−π, π]; ln(1 + dog–sheep
    /// distance); the sheep's distance to the wall): 0 means the dog is straight inside of
    /// the sheep, where approaching pushes the sheep onto the wall, ±π that it is between
    /// sheep and wall, where walking on lifts the sheep off it.
    pub wall_frame: TileCoding,
    /// `frame-walls`: the scale of the wall distances, `"log"` (`ln(1 + d)`) or `"linear"`.
    pub wall_distance: WallDistance,
    /// `raw-eq3`: tiles over the four components of Eq. 3, each in [−1, 1].
    pub raw: TileCoding,
}

impl Default for PushBasisConfig {
    fn default() -> Self {
        PushBasisConfig {
            kind: PushBasisKind::FrameWallsNormal,
            action_axis: ActionAxis::DogToSheep,
            frame: TileCoding {
                tilings: 4,
                tiles: vec![12, 10, 4],
                ranges: vec![[0.0, PI], [0.0, 4.5], [0.0, 1.0]],
            },
            // Two tiles per dimension: wide tiles generalise across wall situations, and
            // the overlapping tilings still tell them apart (finer wall tiles learned worse
            // and cost more when tuned on the bench's own scenarios).
            walls: TileCoding {
                tilings: 2,
                tiles: vec![2, 2, 2, 2],
                ranges: vec![[0.0, PI], [0.0, 4.5], [-PI, PI], [0.0, 2.2]],
            },
            dog_walls: TileCoding {
                tilings: 4,
                tiles: vec![2, 2, 2, 2],
                ranges: vec![[0.0, PI], [-PI, PI], [0.0, 2.2], [0.0, 2.2]],
            },
            wall_frame: TileCoding {
                tilings: 4,
                tiles: vec![8, 4, 3],
                ranges: vec![[-PI, PI], [0.0, 4.5], [0.0, 2.2]],
            },
            wall_distance: WallDistance::Log,
            raw: TileCoding {
                tilings: 8,
                tiles: vec![10, 10, 10, 10],
                ranges: vec![[-1.0, 1.0]; 4],
            },
        }
    }
}

/// Everything that fixes the meaning of a feature index: saved with every policy, and a
/// policy is refused against any other layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushFeatureLayout {
    /// The basis and its tile codings.
    pub basis: PushBasisConfig,
    /// The L distances are normalised by: the side of the training field.
    pub scale: f64,
}

/// A decision's features and the frame its action is read in.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PushObservation {
    /// Indices of the active binary features.
    pub active: Vec<usize>,
    /// How the action maps back to field axes.
    pub frame: ActionFrame,
}

/// Maps an action from the policy's frame to field axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionFrame {
    /// The frame's x axis in field coordinates.
    pub axis: Vec2,
    /// −1 when the frame is mirrored (its y axis flipped), else 1.
    pub mirror: f64,
}

impl Default for ActionFrame {
    fn default() -> Self {
        ActionFrame {
            axis: Vec2::new(1.0, 0.0),
            mirror: 1.0,
        }
    }
}

impl ActionFrame {
    pub fn to_field(&self, a: Vec2) -> Vec2 {
        Vec2::new(a.x, self.mirror * a.y).from_frame(self.axis)
    }
}

/// A built pushing basis.
#[derive(Debug, Clone, PartialEq)]
pub struct PushBasis {
    layout: PushFeatureLayout,
    main: TileCoder,
    walls: Option<TileCoder>,
    dog_walls: Option<TileCoder>,
    wall_frame: Option<TileCoder>,
}

impl PushBasis {
    pub fn new(layout: PushFeatureLayout) -> Result<Self, TileCodingError> {
        if !(layout.scale.is_finite() && layout.scale > 0.0) {
            return Err(TileCodingError(format!(
                "the normalising length L must be positive, got {}",
                layout.scale
            )));
        }
        let b = &layout.basis;
        let (main, walls, dog_walls) = match b.kind {
            PushBasisKind::RawEq3 => (check_dims(&b.raw, 4, "raw")?, None, None),
            PushBasisKind::Frame => (check_dims(&b.frame, 3, "frame")?, None, None),
            PushBasisKind::FrameWalls | PushBasisKind::FrameWallsNormal => (
                check_dims(&b.frame, 3, "frame")?,
                Some(check_dims(&b.walls, 4, "walls")?),
                Some(check_dims(&b.dog_walls, 4, "dog_walls")?),
            ),
        };
        let wall_frame = match b.kind {
            PushBasisKind::FrameWallsNormal => Some(check_dims(&b.wall_frame, 3, "wall_frame")?),
            _ => None,
        };
        Ok(PushBasis {
            layout,
            main,
            walls,
            dog_walls,
            wall_frame,
        })
    }

    pub fn layout(&self) -> &PushFeatureLayout {
        &self.layout
    }

    /// The length of the feature vector.
    pub fn features(&self) -> usize {
        self.coders().map(TileCoder::features).sum()
    }

    /// The coders in the order their features are laid out.
    fn coders(&self) -> impl Iterator<Item = &TileCoder> {
        std::iter::once(&self.main)
            .chain(self.walls.as_ref())
            .chain(self.dog_walls.as_ref())
            .chain(self.wall_frame.as_ref())
    }

    /// How many features every observation activates.
    pub fn active_per_observation(&self) -> usize {
        self.coders().map(TileCoder::tilings).sum()
    }

    /// Fills `out` with the features of `view` and the frame of its action.
    pub fn observe(&self, view: &PushView, out: &mut PushObservation) {
        out.active.clear();
        match self.layout.basis.kind {
            PushBasisKind::RawEq3 => {
                // Eq. 3, normalised by the training L.
                let s = push_state(view.dog, view.sheep, view.target, self.layout.scale);
                self.main.push_active(&s, 0, &mut out.active);
                out.frame = ActionFrame::default();
            }
            PushBasisKind::Frame | PushBasisKind::FrameWalls | PushBasisKind::FrameWallsNormal => {
                self.observe_frame(view, out)
            }
        }
    }

    fn observe_frame(&self, view: &PushView, out: &mut PushObservation) {
        // Each length once: its square root serves both the unit vector and the distance.
        let to_target = view.target - view.sheep;
        let target_distance = to_target.norm();
        let axis = if target_distance > 0.0 {
            to_target * (1.0 / target_distance)
        } else {
            Vec2::new(1.0, 0.0)
        };
        let from_sheep = view.dog - view.sheep;
        let dog_sheep_distance = from_sheep.norm();
        let dog = from_sheep.to_frame(axis);
        let mirror = if dog.y < 0.0 { -1.0 } else { 1.0 };
        let angle = atan2(dog.y.abs(), dog.x);
        let log_distance = ln_1p(dog_sheep_distance);
        let x = [angle, log_distance, target_distance / self.layout.scale];
        self.main.push_active(&x, 0, &mut out.active);
        if let (Some(walls), Some(dog_walls)) = (&self.walls, &self.dog_walls) {
            let (normal, distance, dog_distance) = wall_distances(view);
            let n = normal.to_frame(axis);
            let wall_angle = atan2(mirror * n.y, n.x);
            let scaled = |d: f64| match self.layout.basis.wall_distance {
                WallDistance::Linear => d,
                WallDistance::Log => ln_1p(d.max(0.0)),
            };
            let wall = scaled(distance);
            let base = self.main.features();
            let x = [angle, log_distance, wall_angle, wall];
            walls.push_active(&x, base, &mut out.active);
            let x = [angle, wall_angle, wall, scaled(dog_distance)];
            let base = base + walls.features();
            dog_walls.push_active(&x, base, &mut out.active);
            if let Some(wall_frame) = &self.wall_frame {
                let relative = wall_bearing(angle, wall_angle);
                let x = [relative, log_distance, wall];
                wall_frame.push_active(&x, base + dog_walls.features(), &mut out.active);
            }
        }
        let action_axis = match self.layout.basis.action_axis {
            ActionAxis::SheepToTarget => axis,
            ActionAxis::DogToSheep if dog_sheep_distance > 0.0 => {
                from_sheep * (-1.0 / dog_sheep_distance)
            }
            ActionAxis::DogToSheep => axis,
        };
        out.frame = ActionFrame {
            axis: action_axis,
            mirror,
        };
    }
}

/// The bearing of the dog from the sheep (at `angle` in the mirrored frame) against the
/// wall's inward normal (the outward one is at `wall_angle`), in [−π, π]: 0 when the dog
/// is straight inside of the sheep, ±π when it is straight between sheep and wall.
fn wall_bearing(angle: f64, wall_angle: f64) -> f64 {
    let a = angle - wall_angle - PI;
    if a > PI {
        a - 2.0 * PI
    } else if a < -PI {
        a + 2.0 * PI
    } else {
        a
    }
}

fn check_dims(t: &TileCoding, dims: usize, name: &str) -> Result<TileCoder, TileCodingError> {
    if t.tiles.len() != dims {
        return Err(TileCodingError(format!(
            "the {name} basis has {dims} dimensions, the tile coding {}",
            t.tiles.len()
        )));
    }
    TileCoder::new(t.clone())
}

/// The outward normal of the wall nearest to the sheep, the sheep's distance to it and the
/// dog's distance to the same wall (moving along the outward normal approaches the wall).
fn wall_distances(view: &PushView) -> (Vec2, f64, f64) {
    let (normal, distance) = nearest_wall(view.sheep, view.side);
    let dog_distance = distance - (view.dog - view.sheep).dot(normal);
    (normal, distance, dog_distance)
}

/// The outward normal of the wall of `[0, side]²` nearest to `p`, and the distance to it.
fn nearest_wall(p: Vec2, side: f64) -> (Vec2, f64) {
    [
        (Vec2::new(-1.0, 0.0), p.x),
        (Vec2::new(1.0, 0.0), side - p.x),
        (Vec2::new(0.0, -1.0), p.y),
        (Vec2::new(0.0, 1.0), side - p.y),
    ]
    .into_iter()
    .fold((Vec2::ZERO, f64::INFINITY), |best, w| {
        if w.1 < best.1 {
            w
        } else {
            best
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn basis(config: PushBasisConfig) -> PushBasis {
        PushBasis::new(PushFeatureLayout {
            basis: config,
            scale: 60.0,
        })
        .unwrap()
    }

    #[test]
    fn the_frame_is_invariant_to_rotation_and_mirroring() {
        let b = basis(PushBasisConfig::default());
        // Off the centre, so the sheep's nearest wall is unique.
        let view = PushView {
            dog: Vec2::new(12.0, 25.0),
            sheep: Vec2::new(22.0, 30.0),
            target: Vec2::new(32.0, 33.0),
            side: 60.0,
        };
        let mut o = PushObservation::default();
        b.observe(&view, &mut o);
        // The same configuration reflected in the line x = 30 and turned by a quarter about
        // the centre: symmetries of the field, so the walls look the same too.
        let reflect = |p: Vec2| Vec2::new(60.0 - p.x, p.y);
        let turn = |p: Vec2| Vec2::new(60.0 - p.y, p.x);
        for map in [&reflect as &dyn Fn(Vec2) -> Vec2, &turn] {
            let v = PushView {
                dog: map(view.dog),
                sheep: map(view.sheep),
                target: map(view.target),
                side: 60.0,
            };
            let mut o2 = PushObservation::default();
            b.observe(&v, &mut o2);
            assert_eq!(o.active, o2.active);
            // Action x points from the dog to the sheep in either picture.
            let ahead = o2.frame.to_field(Vec2::new(1.0, 0.0));
            assert!((ahead - (v.sheep - v.dog).unit_or_zero()).norm() < 1e-12);
        }
    }

    #[test]
    fn the_frame_action_turns_back_to_the_field() {
        let b = basis(PushBasisConfig {
            action_axis: ActionAxis::SheepToTarget,
            ..PushBasisConfig::default()
        });
        let mut o = PushObservation::default();
        // Dog south of the sheep, target east: the dog's side (right of the axis) is mirrored.
        let view = PushView {
            dog: Vec2::new(30.0, 20.0),
            sheep: Vec2::new(30.0, 30.0),
            target: Vec2::new(50.0, 30.0),
            side: 60.0,
        };
        b.observe(&view, &mut o);
        assert_eq!(o.frame.mirror, -1.0);
        // Frame +y points towards the dog's side: here south.
        let towards_dog_side = o.frame.to_field(Vec2::new(0.0, 1.0));
        assert!((towards_dog_side - Vec2::new(0.0, -1.0)).norm() < 1e-12);
    }

    #[test]
    fn the_wall_bearing_is_the_angle_between_dog_and_inward_normal() {
        for i in 0..200 {
            let d = Vec2::new((i as f64 * 0.37).cos(), (i as f64 * 0.37).sin()) * 3.0;
            let n = Vec2::new((i as f64 * 1.91).cos(), (i as f64 * 1.91).sin());
            let mirror = if d.y < 0.0 { -1.0 } else { 1.0 };
            let bearing = wall_bearing(atan2(d.y.abs(), d.x), atan2(mirror * n.y, n.x));
            assert!((-PI..=PI).contains(&bearing));
            let between = (d.unit_or_zero().dot(-n)).clamp(-1.0, 1.0).acos();
            assert!(
                (bearing.abs() - between).abs() < 1e-4,
                "{bearing} vs {between}"
            );
        }
        // Outward normal along the frame's x axis: a dog straight between sheep and wall
        // is at ±π, one straight inside at 0.
        assert_eq!(wall_bearing(atan2(0.0, 2.0), atan2(0.0, 1.0)).abs(), PI);
        assert_eq!(wall_bearing(atan2(0.0, -2.0), atan2(0.0, 1.0)), 0.0);
    }

    #[test]
    fn wall_distances_of_sheep_and_dog() {
        let view = PushView {
            dog: Vec2::new(4.0, 0.5),
            sheep: Vec2::new(7.0, 1.5),
            target: Vec2::new(30.0, 30.0),
            side: 60.0,
        };
        assert_eq!(wall_distances(&view), (Vec2::new(0.0, -1.0), 1.5, 0.5));
        let view = PushView {
            dog: Vec2::new(50.0, 30.0),
            sheep: Vec2::new(58.0, 20.0),
            ..view
        };
        assert_eq!(wall_distances(&view), (Vec2::new(1.0, 0.0), 2.0, 10.0));
    }

    #[test]
    fn raw_and_wall_bases_activate_their_tilings() {
        let mut c = PushBasisConfig {
            walls: TileCoding {
                tilings: 4,
                tiles: vec![6, 4, 8, 3],
                ranges: vec![[0.0, PI], [0.0, 4.5], [-PI, PI], [0.0, 6.0]],
            },
            ..PushBasisConfig::default()
        };
        let view = PushView {
            dog: Vec2::new(1.0, 59.0),
            sheep: Vec2::new(0.5, 3.0),
            target: Vec2::new(55.0, 2.0),
            side: 60.0,
        };
        let mut o = PushObservation::default();
        let b = basis(c.clone());
        b.observe(&view, &mut o);
        assert_eq!(o.active.len(), 4 + 4 + 4 + 4);
        assert!(o.active.iter().all(|&i| i < b.features()));
        c.kind = PushBasisKind::FrameWalls;
        let b = basis(c.clone());
        b.observe(&view, &mut o);
        assert_eq!(o.active.len(), 4 + 4 + 4);
        assert!(o.active.iter().all(|&i| i < b.features()));
        c.kind = PushBasisKind::Frame;
        let b = basis(c.clone());
        b.observe(&view, &mut o);
        assert_eq!(o.active.len(), 4);
        c.kind = PushBasisKind::RawEq3;
        let b = basis(c);
        b.observe(&view, &mut o);
        assert_eq!(o.active.len(), 8);
        assert_eq!(o.frame, ActionFrame::default());
    }
}
