//! Where a shepherding episode's flock starts. The paper's start (§5.2.2, docs/model.md §3) is one
//! square of side L/2; under reading B (R_Λ = 55) it is one cluster, so mode selection
//! cannot matter there. Two further layouts make collecting matter or test it: `k`
//! separated groups, each one cluster and no two within R_Λ of each other (the flock
//! starts as exactly `k` clusters), and sheep scattered uniformly over the field.

use crate::error::{non_negative, positive, ParamError};
use crate::geometry::Vec2;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The initial layout of the flock.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum StartLayout {
    /// The paper's: sheep uniform in a square of side L/2 centred in (L/4, 3L/4)².
    #[default]
    Square,
    /// `groups` squares of side `group_side`, any two at least `group_gap` apart (in x or
    /// in y), the sheep shared out as evenly as the count allows (the first `N mod k`
    /// groups one more). The field is cut into a grid of ⌈√k⌉ columns and ⌈k/⌈√k⌉⌉ rows;
    /// `k` distinct cells are drawn, and in each a group is placed uniformly, kept
    /// `group_gap / 2` from every inner cell border. With `group_side·√2 < R_Λ ≤
    /// group_gap` the flock starts as exactly `k` clusters ([`Self::check_clusters`]).
    Groups {
        /// The number of groups k (at least 1; 1 is the paper's square).
        groups: u32,
        /// A group's side.
        group_side: f64,
        /// The least distance between two groups, in x or in y.
        group_gap: f64,
    },
    /// Every sheep uniform over the field.
    Scattered,
}

impl StartLayout {
    /// The paper's start (what a configuration need not write).
    pub fn is_square(&self) -> bool {
        *self == StartLayout::Square
    }

    /// The number of groups the layout places (1 for the square and scattered starts).
    pub fn groups(&self) -> u32 {
        match self {
            StartLayout::Groups { groups, .. } => *groups,
            StartLayout::Square | StartLayout::Scattered => 1,
        }
    }

    /// The grid of cells the groups are placed in: (columns, rows).
    fn grid(groups: u32) -> (u32, u32) {
        let cols = (f64::from(groups).sqrt().ceil() as u32).max(1);
        (cols, groups.div_ceil(cols))
    }

    /// Rejects a layout that cannot be drawn in a field of side `side`, naming the key.
    pub fn validate(&self, side: f64) -> Result<(), ParamError> {
        let StartLayout::Groups {
            groups,
            group_side,
            group_gap,
        } = *self
        else {
            return Ok(());
        };
        if groups == 0 {
            return Err(ParamError::new("env.groups", 0, "must be at least 1"));
        }
        positive("env.group_side", group_side)?;
        non_negative("env.group_gap", group_gap)?;
        let (cols, rows) = StartLayout::grid(groups);
        for n in [cols, rows] {
            let cell = side / f64::from(n);
            // An inner cell keeps half the gap from both its borders, an outer one from one.
            let borders = match n {
                1 => 0.0,
                2 => 0.5,
                _ => 1.0,
            };
            if group_side + borders * group_gap > cell {
                return Err(ParamError::new(
                    "env.groups",
                    groups,
                    format!(
                        "{groups} groups of side {group_side} with gap {group_gap} do not fit \
                         in the field (L = {side}): they go in a {cols} × {rows} grid of cells \
                         of side {cell:.2}, which needs group_side + {borders}·group_gap ≤ {cell:.2}"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Rejects a groups layout that would not start as exactly `groups` clusters under the
    /// attraction range R_Λ = `r_cohesion` (clusters: distance < R_Λ, docs/model.md §3): a group's
    /// diagonal must be shorter than R_Λ and the gap at least R_Λ.
    pub fn check_clusters(&self, r_cohesion: f64) -> Result<(), ParamError> {
        let StartLayout::Groups {
            group_side,
            group_gap,
            ..
        } = *self
        else {
            return Ok(());
        };
        if group_side * std::f64::consts::SQRT_2 >= r_cohesion {
            return Err(ParamError::new(
                "env.group_side",
                group_side,
                format!(
                    "a group's diagonal (group_side·√2) must be shorter than R_Λ = \
                     {r_cohesion}, or a group may start as several clusters"
                ),
            ));
        }
        if group_gap < r_cohesion {
            return Err(ParamError::new(
                "env.group_gap",
                group_gap,
                format!(
                    "must be at least R_Λ = {r_cohesion}, or two groups may start as one \
                     cluster"
                ),
            ));
        }
        Ok(())
    }

    /// Draws `n` sheep positions in a field of side `side`.
    pub fn draw_sheep<R: Rng>(&self, side: f64, n: usize, rng: &mut R) -> Vec<Vec2> {
        let l = side;
        match *self {
            StartLayout::Square => {
                let c = Vec2::new(
                    rng.random_range(l / 4.0..3.0 * l / 4.0),
                    rng.random_range(l / 4.0..3.0 * l / 4.0),
                );
                (0..n)
                    .map(|_| {
                        c + Vec2::new(
                            rng.random_range(-l / 4.0..=l / 4.0),
                            rng.random_range(-l / 4.0..=l / 4.0),
                        )
                    })
                    .collect()
            }
            StartLayout::Scattered => (0..n)
                .map(|_| Vec2::new(rng.random_range(0.0..=l), rng.random_range(0.0..=l)))
                .collect(),
            StartLayout::Groups {
                groups,
                group_side,
                group_gap,
            } => {
                let (cols, rows) = StartLayout::grid(groups);
                // A partial Fisher–Yates shuffle: the first `groups` cells are the chosen ones.
                let mut cells: Vec<u32> = (0..cols * rows).collect();
                for i in 0..groups as usize {
                    let j = rng.random_range(i..cells.len());
                    cells.swap(i, j);
                }
                let range = |index: u32, count: u32| {
                    let cell = l / f64::from(count);
                    let lo =
                        f64::from(index) * cell + if index > 0 { group_gap / 2.0 } else { 0.0 };
                    let hi = f64::from(index + 1) * cell
                        - group_side
                        - if index + 1 < count {
                            group_gap / 2.0
                        } else {
                            0.0
                        };
                    (lo, hi.max(lo))
                };
                let mut sheep = Vec::with_capacity(n);
                let k = groups as usize;
                for (g, &cell) in cells[..k].iter().enumerate() {
                    let (x0, x1) = range(cell % cols, cols);
                    let (y0, y1) = range(cell / cols, rows);
                    let corner = Vec2::new(rng.random_range(x0..=x1), rng.random_range(y0..=y1));
                    let size = n / k + usize::from(g < n % k);
                    sheep.extend((0..size).map(|_| {
                        corner
                            + Vec2::new(
                                rng.random_range(0.0..=group_side),
                                rng.random_range(0.0..=group_side),
                            )
                    }));
                }
                sheep
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clusters::{Flock, FlockKernel};
    use crate::params::SheepParams;
    use crate::streams::stream;

    fn groups(k: u32) -> StartLayout {
        StartLayout::Groups {
            groups: k,
            group_side: 30.0,
            group_gap: 60.0,
        }
    }

    #[test]
    fn groups_start_as_exactly_k_clusters_under_reading_b() {
        let r = SheepParams::default().r_cohesion;
        let (mut kernel, mut flock) = (FlockKernel::new(), Flock::default());
        for k in 1..=4 {
            let layout = groups(k);
            layout.validate(200.0).unwrap();
            layout.check_clusters(r).unwrap();
            let mut rng = stream(u64::from(k));
            for _ in 0..200 {
                let sheep = layout.draw_sheep(200.0, 50, &mut rng);
                assert_eq!(sheep.len(), 50);
                assert!(sheep
                    .iter()
                    .all(|p| (0.0..=200.0).contains(&p.x) && (0.0..=200.0).contains(&p.y)));
                kernel.analyse(&sheep, r, &mut flock);
                assert_eq!(flock.cluster_sizes.len(), k as usize);
                let mut sizes = flock.cluster_sizes.clone();
                sizes.sort_unstable();
                assert!(sizes[k as usize - 1] - sizes[0] <= 1, "{sizes:?}");
            }
        }
    }

    #[test]
    fn layouts_that_cannot_fit_or_split_are_refused_with_the_key_named() {
        assert_eq!(
            groups(0).validate(200.0).unwrap_err().parameter,
            "env.groups"
        );
        let e = groups(9).validate(200.0).unwrap_err();
        assert_eq!(e.parameter, "env.groups");
        assert!(e.rule.contains("3 × 3"), "{e}");
        let wide = StartLayout::Groups {
            groups: 2,
            group_side: 40.0,
            group_gap: 60.0,
        };
        assert_eq!(
            wide.check_clusters(55.0).unwrap_err().parameter,
            "env.group_side"
        );
        let close = StartLayout::Groups {
            groups: 2,
            group_side: 30.0,
            group_gap: 50.0,
        };
        assert_eq!(
            close.check_clusters(55.0).unwrap_err().parameter,
            "env.group_gap"
        );
        assert!(StartLayout::Square.validate(1.0).is_ok());
        assert!(StartLayout::Scattered.check_clusters(0.1).is_ok());
    }

    #[test]
    fn scattered_sheep_cover_the_field() {
        let sheep = StartLayout::Scattered.draw_sheep(200.0, 2000, &mut stream(3));
        let corner = |x: bool, y: bool| {
            sheep
                .iter()
                .filter(|p| (p.x < 100.0) == x && (p.y < 100.0) == y)
                .count()
        };
        for (x, y) in [(true, true), (true, false), (false, true), (false, false)] {
            assert!((400..600).contains(&corner(x, y)));
        }
    }
}
