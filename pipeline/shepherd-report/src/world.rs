//! The main env an evaluation ran in, `N` and `L` of its resolved configuration
//! (`main.n_sheep`, `main.side` of a mode-selection cell; `env.n_sheep`, `env.side` of a
//! Strömbom cell in the main env). Results are set side by side, and paired scenario by
//! scenario, only within one world: the same scenario seed draws another scenario at
//! another N or L. Every cell of the paper's protocol runs in Table 3's main row. A flock
//! starting as k groups (`main.groups`, `env.groups`; 1 when not written: the paper's
//! square) is another world too.

use crate::contract::{MODE_EVAL, SELECTOR_EVAL, STROMBOM_EVAL};
use crate::input::CellInput;

/// Table 3's main row, against which a world's density is read.
pub const MAIN_SHEEP: f64 = 50.0;
pub const MAIN_SIDE: f64 = 200.0;

/// N and L of a main env.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct World {
    pub n_sheep: u64,
    /// L in thousandths (exact comparison of values written with a few decimals).
    side_milli: u64,
    /// k: the groups the flock starts as (1: the paper's square).
    pub groups: u64,
}

impl World {
    pub fn new(n_sheep: u64, side: f64) -> Self {
        World {
            n_sheep,
            side_milli: (side * 1000.0).round() as u64,
            groups: 1,
        }
    }

    /// The main env of an evaluation cell, if its configuration states it.
    pub fn of(cell: &CellInput) -> Option<World> {
        let prefix = match cell.kind.as_str() {
            k if k == MODE_EVAL || k == SELECTOR_EVAL => "main",
            k if k == STROMBOM_EVAL => {
                let preset = cell
                    .axes
                    .get("env.preset")
                    .or_else(|| cell.config_summary.get("env.preset"));
                if preset.is_some_and(|p| p != "main") {
                    return None;
                }
                "env"
            }
            _ => return None,
        };
        let get = |key: &str| cell.config_summary.get(&format!("{prefix}.{key}"));
        let n_sheep = get("n_sheep")?.parse().ok()?;
        let side: f64 = get("side")?.parse().ok()?;
        let groups = match get("groups") {
            Some(k) => k.parse().ok()?,
            None => 1,
        };
        Some(World {
            groups,
            ..World::new(n_sheep, side)
        })
    }

    /// L.
    pub fn side(&self) -> f64 {
        self.side_milli as f64 / 1000.0
    }

    /// Sheep per 10,000 square units of field (Table 3's main row: 12.5).
    pub fn density(&self) -> f64 {
        self.n_sheep as f64 / (self.side() * self.side()) * 1e4
    }

    /// L = 200·√(N/50): the main row's density (within a thousandth of L).
    pub fn at_main_density(&self) -> bool {
        let side = MAIN_SIDE * (self.n_sheep as f64 / MAIN_SHEEP).sqrt();
        (self.side() - side).abs() <= 1e-3 + 1e-9 * side
    }

    /// L = 200, the main row's field.
    pub fn at_main_side(&self) -> bool {
        self.side_milli == (MAIN_SIDE * 1000.0) as u64
    }

    /// Table 3's main row (N = 50, L = 200); an unstated world is taken to be it.
    pub fn is_table3_main(world: Option<World>) -> bool {
        world.is_none_or(|w| w.at_main_density() && w.at_main_side())
    }

    /// `N = 500, L = 632.456`.
    pub fn label(&self) -> String {
        format!("N = {}, L = {}", self.n_sheep, trim(self.side()))
    }
}

/// A number with at most three decimals, trailing zeros dropped.
pub fn trim(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(kind: &str, summary: &[(&str, &str)]) -> CellInput {
        CellInput {
            kind: kind.into(),
            config_summary: summary
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            ..CellInput::default()
        }
    }

    #[test]
    fn worlds_come_from_the_main_env_of_evaluation_cells() {
        let w = World::of(&cell(
            MODE_EVAL,
            &[("main.n_sheep", "500"), ("main.side", "632.4555320336759")],
        ))
        .unwrap();
        assert_eq!(w.n_sheep, 500);
        assert!(w.at_main_density() && !w.at_main_side());
        assert_eq!(w.label(), "N = 500, L = 632.456");
        let main = World::of(&cell(
            STROMBOM_EVAL,
            &[
                ("env.preset", "main"),
                ("env.n_sheep", "50"),
                ("env.side", "200.0"),
            ],
        ));
        assert!(main.is_some_and(|w| w.at_main_density() && w.at_main_side()));
        assert_eq!((main.unwrap().density() * 10.0).round(), 125.0);
        let simplified = cell(
            STROMBOM_EVAL,
            &[
                ("env.preset", "simplified"),
                ("env.n_sheep", "15"),
                ("env.side", "50.0"),
            ],
        );
        assert_eq!(World::of(&simplified), None);
        assert_eq!(
            World::of(&cell(
                "mode-train",
                &[("main.n_sheep", "50"), ("main.side", "200.0")]
            )),
            None
        );
    }
}
