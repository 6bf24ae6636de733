//! The engine's errors: [`Error`] (bad input, or an output that could not be written),
//! [`InputError`], the error of bad input that names the file and, where known, line and
//! column, and [`ValueError`], a value that breaks a rule of the model before anyone
//! knows which file it came from. [`Error::exit_code`] is the one place that says which
//! failures are bad input (status 2) and which are not (status 1). The faces have
//! errors of their own ([`crate::report::ReportError`] for figures,
//! [`crate::tui::TuiError`] for the terminal), converted by the binary at its edge.

use std::fmt;
use std::path::{Path, PathBuf};

/// Everything that can go wrong, as the binary reports it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a file or a value given by the user.
    #[error(transparent)]
    Input(#[from] InputError),
    /// An output that could not be written (or a directory that could not be made).
    #[error("{}: cannot {what}: {source}", path_label(path))]
    Io {
        /// The output.
        path: PathBuf,
        /// What was attempted: "create", "write", "create its directory"...
        what: &'static str,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// The exit status: 2 for bad input, 1 for everything else.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) => 2,
            _ => 1,
        }
    }

    /// An I/O failure on `path` while attempting `what`.
    pub fn io(path: &Path, what: &'static str, source: std::io::Error) -> Error {
        Error::Io { path: path.to_path_buf(), what, source }
    }
}

/// A value that breaks a rule of the model (a configuration key out of its range, a
/// controller file that does not hold together, a parameter that is not a number, an
/// unknown method), with the message that names it. Where the value came from a file
/// or a flag, the caller makes it an [`InputError`] naming that ([`ValueError::at`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ValueError(pub String);

impl From<String> for ValueError {
    fn from(s: String) -> Self {
        ValueError(s)
    }
}

impl From<&str> for ValueError {
    fn from(s: &str) -> Self {
        ValueError(s.to_string())
    }
}

impl From<ValueError> for String {
    fn from(e: ValueError) -> String {
        e.0
    }
}

impl ValueError {
    /// The error as bad input from `path` (a file, or a flag such as `--param`).
    pub fn at(self, path: &Path) -> InputError {
        InputError::invalid(path, self.0)
    }
}

/// A problem with a file or a value given by the user.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file (or flag) at fault.
    pub path: PathBuf,
    /// The line, where known (1-based).
    pub line: Option<usize>,
    /// The column, where known (1-based, characters).
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", path_label(&self.path))?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for InputError {}

impl InputError {
    /// An error of `path` with no position.
    pub fn invalid(path: &Path, message: impl Into<String>) -> Self {
        Self { path: path.to_path_buf(), line: None, column: None, message: message.into() }
    }

    /// An error at line `line` of `path`.
    pub fn at_line(path: &Path, line: usize, message: impl Into<String>) -> Self {
        Self { path: path.to_path_buf(), line: Some(line), column: None, message: message.into() }
    }

    /// An error located at a byte offset of `text`.
    pub fn at_offset(path: &Path, text: &str, offset: usize, message: impl Into<String>) -> Self {
        let (line, column) = line_col(text, offset);
        Self { path: path.to_path_buf(), line: Some(line), column: Some(column), message: message.into() }
    }

    /// A TOML syntax or schema error, located where the parser knows it.
    pub fn toml(path: &Path, text: &str, e: &toml::de::Error) -> Self {
        let message = e.message().trim().to_string();
        match e.span() {
            Some(span) => Self::at_offset(path, text, span.start, message),
            None => Self::invalid(path, message),
        }
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let mut cut = offset;
    while !text.is_char_boundary(cut) {
        cut -= 1;
    }
    let before = &text[..cut];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

pub(crate) fn io_error(path: &Path, e: &std::io::Error) -> InputError {
    let what = match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => e.to_string(),
    };
    InputError::invalid(path, what)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        let t = "ab\ncde\nf";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 4), (2, 2));
        assert_eq!(line_col(t, 7), (3, 1));
        assert_eq!(line_col(t, 100), (3, 2));
    }

    #[test]
    fn bad_input_exits_2_and_the_rest_1() {
        let input = Error::from(InputError::at_line(Path::new("d.csv"), 3, "bad row"));
        assert_eq!((input.exit_code(), input.to_string()), (2, "d.csv:3: bad row".to_string()));
        let denied = std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        let io = Error::io(Path::new("out/r.json"), "write", denied);
        assert_eq!(io.exit_code(), 1);
        assert!(io.to_string().starts_with("out/r.json: cannot write: "), "{io}");
    }

    #[test]
    fn display_names_file_line_and_column() {
        let e = InputError::at_offset(Path::new("a.toml"), "x\ny = ", 4, "bad");
        assert_eq!(e.to_string(), "a.toml:2:3: bad");
    }
}

/// Text with its control characters escaped (`\u{1b}`, `\n`), so that no raw ESC or
/// newline from a name or path reaches a terminal, a table or an SVG.
pub fn printable(s: &str) -> String {
    s.chars().flat_map(|c| if c.is_control() { c.escape_default().collect::<Vec<char>>() } else { vec![c] }).collect()
}

/// A path as messages, tables and reports show it ([`printable`]).
pub fn path_label(p: impl AsRef<Path>) -> String {
    printable(&p.as_ref().display().to_string())
}

/// The most characters of a user's value an error message quotes.
pub const SHOWN_CHARS: usize = 60;

/// A user's value as a message quotes it: control characters escaped (so no raw ESC
/// reaches a terminal) and cut after [`SHOWN_CHARS`] characters with the length said, so
/// a 10 MB field makes a one-line message.
pub fn shown(s: &str) -> String {
    let n = s.chars().count();
    let mut out = printable(&s.chars().take(SHOWN_CHARS).collect::<String>());
    if n > SHOWN_CHARS {
        out.push_str(&format!("... ({n} characters)"));
    }
    out
}

#[cfg(test)]
mod shown_tests {
    #[test]
    fn a_value_is_quoted_short_and_without_control_characters() {
        assert_eq!(super::shown("12.5"), "12.5");
        assert_eq!(super::shown("a\u{1b}[2Jb\n"), "a\\u{1b}[2Jb\\n");
        let long = "9".repeat(10_000_000);
        let s = super::shown(&long);
        assert!(s.len() < 100 && s.ends_with("... (10000000 characters)"), "{s}");
    }
}

/// `n` and the noun, singular for one ("1 row", "2 rows", "0 rules").
pub fn count(n: impl Into<u64>, singular: &str) -> String {
    let n = n.into();
    if n == 1 { format!("1 {singular}") } else { format!("{n} {singular}s") }
}

#[cfg(test)]
mod count_tests {
    #[test]
    fn one_is_singular_the_rest_plural() {
        assert_eq!(super::count(1u32, "row"), "1 row");
        assert_eq!(super::count(0u32, "row"), "0 rows");
        assert_eq!(super::count(44u64, "rule"), "44 rules");
    }
}
