//! `shepherd summary`: reports/CLAIMS.md and README.md's results block are generated from
//! the reports' claims ledgers, and `--check` fails when either is stale — in a scratch
//! repository, and in this repository itself (the committed README and reports).

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_shepherd");

fn summary(root: &Path, check: bool) -> Output {
    let mut args = vec!["summary", "--root", root.to_str().unwrap()];
    if check {
        args.push("--check");
    }
    Command::new(BIN)
        .args(&args)
        .output()
        .expect("shepherd runs")
}

const LEDGER: &str = "claim,paper §,our measurement,test,verdict,source table\n\
\"\"\"success of 91.3%\"\"\",§6.1.2,\"success (%) curriculum: 93.1 against the paper's 91.3\",run-level t-test,reproduced,tables/push_evaluation.csv\n";

#[test]
fn the_block_and_claims_md_come_from_the_ledgers_and_staleness_fails_the_check() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    fs::create_dir_all(root.join("reports/paper/tables")).unwrap();
    fs::write(root.join("reports/paper/tables/claims.csv"), LEDGER).unwrap();
    fs::write(
        root.join("README.md"),
        "# Title\n\n<!-- results:begin -->\nold numbers\n<!-- results:end -->\n\nrest\n",
    )
    .unwrap();
    assert_eq!(summary(root, true).status.code(), Some(2), "stale at first");
    assert!(summary(root, false).status.success());
    let readme = fs::read_to_string(root.join("README.md")).unwrap();
    assert!(!readme.contains("old numbers"), "{readme}");
    assert!(readme.starts_with("# Title\n\n<!-- results:begin -->"));
    assert!(readme.ends_with("<!-- results:end -->\n\nrest\n"));
    assert!(readme.contains("**reproduced**"), "{readme}");
    assert!(readme.contains("93.1 against the paper's 91.3"), "{readme}");
    let claims = fs::read_to_string(root.join("reports/CLAIMS.md")).unwrap();
    assert!(claims.contains("## [paper](paper/report.md)"), "{claims}");
    assert!(
        summary(root, true).status.success(),
        "current after writing"
    );

    // A re-rendered report with another verdict: the block is stale until regenerated.
    fs::write(
        root.join("reports/paper/tables/claims.csv"),
        LEDGER.replace(",reproduced,", ",not reproduced,"),
    )
    .unwrap();
    let out = summary(root, true);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("stale") && err.contains("README.md"), "{err}");
}

#[test]
fn this_repository_s_results_block_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = summary(&root, true);
    assert!(
        out.status.success(),
        "README.md's results block or reports/CLAIMS.md is stale; run `just summary`: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}
