//! Taking what the workbench made to a robot: a saved controller as one C99 file
//! ([`c`]), an arena as a Webots world ([`wbt`]). `sfsl export` writes them;
//! `docs/controllers.md` says how to use them.

pub mod c;
pub mod wbt;

/// A number as a C or VRML literal that reads back to the same `f64` (Rust's shortest
/// round-trip form, with a decimal point so that C reads a double).
pub(crate) fn literal(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) || !v.is_finite() { s } else { format!("{s}.0") }
}

#[cfg(test)]
mod tests {
    use super::literal;

    #[test]
    fn literals_read_back_exactly() {
        for v in [0.0, -45.0, 0.1, 1.0 / 3.0, 1e-300, 123456789.125, -7.5e12] {
            let s = literal(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(s.contains(['.', 'e']), "{s}");
        }
    }
}
