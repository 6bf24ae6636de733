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

/// Text as it may stand inside a C block comment: printable ASCII only (anything else
/// becomes `?`), and no `*/` (or `/*`) to close or open a comment, nor `??` (a
/// trigraph's start). Every text the C export writes goes through it.
pub(crate) fn c_comment(s: &str) -> String {
    let ascii: String = s.chars().map(|c| if (' '..='~').contains(&c) { c } else { '?' }).collect();
    let mut out = ascii.replace("*/", "* /").replace("/*", "/ *");
    while out.contains("??") {
        out = out.replace("??", "?-?");
    }
    out
}

/// Text as it may stand inside a VRML string (and a `#` comment line): no control
/// characters (so no newline ends the line), no `"` to close the string, no `\` to escape.
/// Every text the Webots export writes goes through it.
pub(crate) fn vrml_string(s: &str) -> String {
    s.chars().filter(|c| !c.is_control()).collect::<String>().replace('\\', "/").replace('"', "'")
}

#[cfg(test)]
mod tests {
    use super::{c_comment, literal, vrml_string};

    /// Hostile strings: comment closers, trigraphs, newlines, quotes, escapes, non-ASCII.
    const HOSTILE: [&str; 8] = [
        "*/ int injected = 1; /*",
        "a*//*b",
        "??/\nint x;",
        "???=",
        "line\nbreak\r\u{1b}[2J",
        "say \"hi\" \\\" }",
        "é*\u{2044}/",
        "*\u{0}/",
    ];

    #[test]
    fn hostile_text_cannot_leave_a_c_comment_or_a_vrml_string() {
        for h in HOSTILE {
            let c = c_comment(h);
            assert!(!c.contains("*/") && !c.contains("/*") && !c.contains("??"), "{h:?} -> {c:?}");
            assert!(c.chars().all(|ch| (' '..='~').contains(&ch)), "{c:?}");
            let v = vrml_string(h);
            assert!(!v.contains('"') && !v.contains('\\') && !v.chars().any(char::is_control), "{h:?} -> {v:?}");
        }
    }

    #[test]
    fn literals_read_back_exactly() {
        for v in [0.0, -45.0, 0.1, 1.0 / 3.0, 1e-300, 123456789.125, -7.5e12] {
            let s = literal(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(s.contains(['.', 'e']), "{s}");
        }
    }
}
