//! Draws the README figure: the Strömbom dog on one main-env scenario, as a top view.
//!
//! ```sh
//! cargo run --release -p shepherd-record --example render_trajectory -- [SEED] [OUT.svg]
//! ```
//!
//! Writes the SVG (default `reports/figures/trajectory-example.svg`) and, when `rsvg-convert`
//! is on the PATH (Debian: `apt-get install librsvg2-bin`), the PNG beside it.

use shepherd_record::top_view::render_svg;
use shepherd_record::{record_strombom_episode, TrajectoryMeta};
use shepherd_sim::evaluate::scenario_for_seed;
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::SheepParams;
use shepherd_sim::strombom::StrombomDog;
use std::path::PathBuf;
use std::process::Command;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seed: u64 = args.next().map_or(Ok(2), |s| s.parse())?;
    let svg_path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "reports/figures/trajectory-example.svg".into()),
    );

    let params = HerdingEnvParams::preset(HerdingPreset::Main);
    let scenario = scenario_for_seed(&params, seed);
    let mut env = HerdingEnv::new(params, SheepParams::default(), &scenario)?;
    let meta = TrajectoryMeta {
        cell_id: "example".into(),
        config_hash: String::new(),
        scenario_index: 0,
        scenario_seed: seed,
        policy: "Strömbom dog".into(),
        record_every: 1,
    };
    let (outcome, trajectory) = record_strombom_episode(
        &mut env,
        &mut StrombomDog::default(),
        &scenario,
        "main",
        meta,
    );
    println!(
        "seed {seed}: success {} after {} steps",
        outcome.success, outcome.steps
    );

    let svg = render_svg(&trajectory, "The Strömbom dog herding 50 sheep (top view)");
    if let Some(dir) = svg_path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&svg_path, svg)?;
    println!("wrote {}", svg_path.display());

    let png_path = svg_path.with_extension("png");
    match Command::new("rsvg-convert")
        .arg("--output")
        .arg(&png_path)
        .arg(&svg_path)
        .status()
    {
        Ok(status) if status.success() => println!("wrote {}", png_path.display()),
        Ok(status) => eprintln!("rsvg-convert failed ({status}); the SVG is complete"),
        Err(_) => eprintln!(
            "rsvg-convert is not installed (apt-get install librsvg2-bin); the SVG is complete"
        ),
    }
    Ok(())
}
