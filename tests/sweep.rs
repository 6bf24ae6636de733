//! A sweep cut into slices (`--cell-range`) and joined by `sfsl merge` is, byte for byte,
//! the sweep that was never cut; a missing or repeated slice is refused.

use std::path::Path;

mod common;
use common::run;

fn sweep(out: &Path, range: Option<&str>) {
    let mut a = vec![
        "sweep",
        "--param",
        "temperature=0.0001,0.001",
        "--param",
        "alpha0=0.2,0.8",
        "--methods",
        "sfsl,fsl",
        "--runs",
        "2",
    ];
    if let Some(r) = range {
        a.extend(["--cell-range", r]);
    }
    a.extend(["--out", out.to_str().unwrap()]);
    let o = run(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn sliced_and_merged_is_the_whole_sweep() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    sweep(&d("whole"), None);
    sweep(&d("a"), Some("0..1"));
    sweep(&d("b"), Some("1..3"));
    sweep(&d("c"), Some("3..4"));
    // Given in any order.
    let o = run(&[
        "merge",
        d("c").to_str().unwrap(),
        d("a").to_str().unwrap(),
        d("b").to_str().unwrap(),
        "--out",
        d("m").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(files(&d("m")) == files(&d("whole")), "the merged sweep differs from the whole one");
    assert!(files(&d("whole")).iter().any(|(n, _)| n == "heat-ldi.svg"));
    // A gap, and an overlap.
    for (dirs, what) in [(vec!["a", "c"], "missing or overlaps"), (vec!["a", "b", "b", "c"], "missing or overlaps")] {
        let mut args = vec!["merge".to_string()];
        args.extend(dirs.iter().map(|x| d(x).display().to_string()));
        args.extend(["--out".to_string(), d("bad").display().to_string()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(what), "{err}");
    }
    let o = run(&["sweep", "--param", "alpha0=0.2,0.8", "--cell-range", "1..5", "--runs", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--cell-range: 1..5 is not within the grid's 2 cells"));
}
