//! The default experiment's report and figures, committed under `tests/golden/` (docs/findings.md
//! shows them), must be what the code produces: `sfsl --batch --runs 30 --out`
//! is rerun and compared byte for byte. After a deliberate change of the model,
//! regenerate them with `SFSL_BLESS=1 cargo test --test golden` and say why in the commit.

mod common;
use std::path::Path;
use std::process::Command;

#[test]
fn default_report_matches_the_committed_one() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_sfsl"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["--batch", "--runs", "30", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    let mut produced: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap())
        // results.json is checked by the report tests; the manifest holds its hash; the
        // controllers (stamped with the time) by tests/controllers.rs.
        .filter(|e| {
            e.file_name() != "results.json" && e.file_name() != "manifest.json" && e.file_name() != "controllers"
        })
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    produced.push(("table.txt".to_string(), table.into_bytes()));
    produced.sort();
    if common::bless() {
        std::fs::create_dir_all(&golden).unwrap();
        for (name, bytes) in &produced {
            std::fs::write(golden.join(name), bytes).unwrap();
        }
        return;
    }
    for (name, bytes) in &produced {
        let want =
            std::fs::read(golden.join(name)).unwrap_or_else(|_| panic!("tests/golden/{name} is missing; bless it"));
        assert!(
            want == *bytes,
            "tests/golden/{name} differs from what the code produces; if the change is deliberate, run SFSL_BLESS=1 cargo test --test golden"
        );
    }
    let committed = std::fs::read_dir(&golden).unwrap().count();
    assert_eq!(committed, produced.len(), "tests/golden holds files the code no longer produces");
}
