//! Writes the report of the synthetic test experiment, to look at:
//! `cargo run -p shepherd-report --example synthetic_report -- /tmp/synthetic-report`;
//! a second argument picks another shape (`paper-like`, `push-ablations-like`,
//! `readings-like`, `paired`). Synthetic numbers only: never a reference report.

#[path = "../tests/synthetic/mod.rs"]
mod synthetic;

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "synthetic-report".to_string());
    let input = match std::env::args().nth(2).as_deref() {
        None => synthetic::experiment(),
        Some("paper-like") => synthetic::variants::paper_like(),
        Some("push-ablations-like") => synthetic::variants::push_ablations_like(),
        Some("readings-like") => synthetic::variants::readings_like(),
        Some("paired") => synthetic::variants::paired_case(),
        Some(other) => {
            eprintln!("error: no synthetic experiment `{other}`");
            std::process::exit(2);
        }
    };
    match synthetic::written::write_report(&input, std::path::Path::new(&out)) {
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
