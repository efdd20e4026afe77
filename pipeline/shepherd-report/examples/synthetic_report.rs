//! Writes the report of the synthetic test experiment, to look at:
//! `cargo run -p shepherd-report --example synthetic_report -- /tmp/synthetic-report`.
//! Synthetic numbers only: never a reference report.

#[path = "../tests/synthetic/mod.rs"]
mod synthetic;

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "synthetic-report".to_string());
    match shepherd_report::write_report(&synthetic::experiment(), std::path::Path::new(&out)) {
        Ok(summary) => println!(
            "wrote {} ({} cells used, {} missing)",
            summary.report_html.display(),
            summary.cells_used,
            summary.missing.len()
        ),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
