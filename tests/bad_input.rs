//! Bad input, tried hard: generated and mutated arena TOML and demonstration CSV files.
//! Every case either parses or is refused with a message naming the file; none panics,
//! hangs or allocates without bound. In process for thousands of cases, through the
//! real binary (exit status 2) for a sample, and the huge files behind `--ignored`.

use proptest::prelude::*;
use std::path::Path;
mod common;

use sfsl::demo;
use sfsl::sim::Arena;

const ARENA: &str = include_str!("../arenas/test-1.toml");

fn demo_text() -> String {
    let mut t = String::from("t,x_cm,y_cm,heading_deg,s_left,s_front,s_right,theta_deg,action_deg,mode\n");
    for i in 0..20 {
        t.push_str(&format!(
            "{i},{}.5,40.0,90.0,0.0,{}.0,12.5,-30.0,{}.0,{}\n",
            10 + i,
            i * 50,
            i % 45,
            if i % 3 == 0 { "avoid" } else { "seek" }
        ));
    }
    t
}

/// Tokens that break a file in the ways people and programs do.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e309",
    "-1e309",
    "1e300",
    "-0.0",
    "\"x\"",
    "[]",
    "{}",
    "true",
    "-1",
    "0",
    "99999999999999999999",
    "[[box]]",
    "[[route]]",
    "size_cm",
    "=",
    ",",
    "\n",
    "\"",
    "'",
    "#",
    "\u{0}",
    "\u{feff}",
    "é",
    "[",
    "]",
    ",,,,",
    "avoid",
];

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Delete(usize, usize),
    Insert(usize, usize),
    Replace(usize, usize, usize),
    Repeat(usize, usize, usize),
    Bytes(usize, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 0..40usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), 0..12usize, 0..TOKENS.len()).prop_map(|(a, n, t)| Mutation::Replace(a, n, t)),
        (any::<usize>(), 1..60usize, 1..200usize).prop_map(|(a, n, k)| Mutation::Repeat(a, n, k)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..16)).prop_map(|(a, b)| Mutation::Bytes(a, b)),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for m in muts {
        let at = |a: usize, len: usize| if len == 0 { 0 } else { a % (len + 1) };
        match m {
            Mutation::Truncate(a) => {
                let k = at(*a, b.len());
                b.truncate(k);
            }
            Mutation::Delete(a, n) => {
                let k = at(*a, b.len());
                let e = (k + n).min(b.len());
                b.drain(k..e);
            }
            Mutation::Insert(a, t) => {
                let k = at(*a, b.len());
                b.splice(k..k, TOKENS[*t].bytes());
            }
            Mutation::Replace(a, n, t) => {
                let k = at(*a, b.len());
                let e = (k + n).min(b.len());
                b.splice(k..e, TOKENS[*t].bytes());
            }
            Mutation::Repeat(a, n, k) => {
                let s = at(*a, b.len());
                let e = (s + n).min(b.len());
                let piece = b[s..e].to_vec();
                for _ in 0..*k {
                    b.splice(e..e, piece.iter().copied());
                }
            }
            Mutation::Bytes(a, bytes) => {
                let k = at(*a, b.len());
                b.splice(k..k, bytes.iter().copied());
            }
        }
    }
    b
}

/// Parses an arena from bytes the way the binary does: through a file.
fn arena_case(bytes: &[u8]) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("case.toml");
    std::fs::write(&p, bytes).unwrap();
    match Arena::load(&p, 3.5) {
        Ok(a) => assert!(a.width > 0.0 && a.width <= 1000.0 && a.solids.len() <= 10_000),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with(&p.display().to_string()), "{msg}");
            assert!(!e.message.is_empty());
        }
    }
}

fn demo_case(bytes: &[u8]) {
    let p = Path::new("case.csv");
    match demo::parse(p, bytes) {
        Ok(rows) => {
            for r in rows {
                assert!((-45.0..=45.0).contains(&r.action_deg) && (-180.0..=180.0).contains(&r.theta_deg));
                assert!(r.groups.front.is_finite() && r.x_cm.is_finite());
            }
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with("case.csv"), "{msg}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_arenas_parse_or_are_refused(muts in prop::collection::vec(mutation(), 1..6)) {
        arena_case(&apply(ARENA, &muts));
    }

    #[test]
    fn mutated_demos_parse_or_are_refused(muts in prop::collection::vec(mutation(), 1..6)) {
        demo_case(&apply(&demo_text(), &muts));
    }

    #[test]
    fn random_bytes_are_refused(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        arena_case(&bytes);
        demo_case(&bytes);
    }
}

/// Runs the binary on a file and checks: exit 0, or exit 2 with a message naming it.
fn through_binary(args: &[&str], file: &Path) {
    let o = common::run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    match o.status.code() {
        Some(0) => {}
        Some(2) => assert!(err.contains(&file.display().to_string()), "{err}"),
        other => panic!("exit {other:?}: {err}"),
    }
}

#[test]
fn the_binary_refuses_bad_files_with_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 40,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let k = std::cell::Cell::new(0);
    runner
        .run(&prop::collection::vec(mutation(), 1..5), |muts| {
            k.set(k.get() + 1);
            let a = dir.path().join(format!("a{}.toml", k.get()));
            std::fs::write(&a, apply(ARENA, &muts)).unwrap();
            through_binary(&["--batch", "--runs", "1", "--methods", "fsl", "--test-arena", a.to_str().unwrap()], &a);
            let d = dir.path().join(format!("d{}.csv", k.get()));
            std::fs::write(&d, apply(&demo_text(), &muts)).unwrap();
            through_binary(&["--batch", "--runs", "1", "--methods", "lse", "--demos", d.to_str().unwrap()], &d);
            Ok(())
        })
        .unwrap();
}

#[test]
#[ignore = "heavy: a million rows and a 100 MB file; run by .ci/run"]
fn huge_files_are_refused_quickly() {
    let dir = tempfile::tempdir().unwrap();
    // A million valid rows: over the row limit.
    let rows = dir.path().join("million.csv");
    let mut t = demo_text();
    let line = "1,10.0,40.0,90.0,0.0,150.0,0.0,10.0,-45.0,avoid\n";
    t.reserve(line.len() * 1_000_000);
    for _ in 0..1_000_000 {
        t.push_str(line);
    }
    std::fs::write(&rows, &t).unwrap();
    let e = demo::read(&rows).unwrap_err();
    assert!(e.message.contains("more than 500000 rows"), "{e}");
    // 100 MB: refused before it is read.
    let big = dir.path().join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(100 << 20).unwrap();
    let e = demo::read(&big).unwrap_err();
    assert!(e.message.contains("larger than the limit"), "{e}");
    through_binary(&["--batch", "--runs", "1", "--demos", big.to_str().unwrap()], &big);
    let bigtoml = dir.path().join("big.toml");
    std::fs::File::create(&bigtoml).unwrap().set_len(100 << 20).unwrap();
    through_binary(&["--batch", "--runs", "1", "--arena", bigtoml.to_str().unwrap()], &bigtoml);
    // Deeply repeated tables: 100,000 boxes.
    let many = dir.path().join("many.toml");
    let mut m = String::from("size_cm = [1000.0, 1000.0]\n");
    for i in 0..100_000 {
        m.push_str(&format!("[[box]]\ncenter_cm=[{}.5,5]\nsize_cm=[1,1]\n", i % 999));
    }
    std::fs::write(&many, &m).unwrap();
    through_binary(&["--batch", "--runs", "1", "--arena", many.to_str().unwrap()], &many);
    // Deep nesting.
    let deep = dir.path().join("deep.toml");
    std::fs::write(&deep, format!("size_cm = {}{}\n", "[".repeat(400_000), "]".repeat(400_000))).unwrap();
    through_binary(&["--batch", "--runs", "1", "--arena", deep.to_str().unwrap()], &deep);
}
