//! Errors of bad input, as values that name the file and, where known, line and column.
//!
//! Every file the program reads (arena, demonstration, configuration) goes through
//! [`read_text_limited`], so a huge file or a directory gets a message, never an
//! allocation of its whole size or a panic. The binary maps [`InputError`] to exit
//! status 2.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest input file read (arenas, configurations); demonstration files have
/// their own, larger limit.
pub const MAX_TEXT_BYTES: u64 = 1 << 20;

/// A problem with a file or a value given by the user.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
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
    pub fn invalid(path: &Path, message: impl Into<String>) -> Self {
        Self { path: path.to_path_buf(), line: None, column: None, message: message.into() }
    }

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
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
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

/// Reads a UTF-8 text file of at most [`MAX_TEXT_BYTES`].
pub fn read_text_limited(path: &Path) -> Result<String, InputError> {
    read_text_with_limit(path, MAX_TEXT_BYTES)
}

/// Reads a UTF-8 text file of at most `limit` bytes, without reading past the limit.
pub fn read_text_with_limit(path: &Path, limit: u64) -> Result<String, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| io_error(path, &e))?;
    if meta.is_dir() {
        return Err(InputError::invalid(path, "is a directory, not a file"));
    }
    let file = std::fs::File::open(path).map_err(|e| io_error(path, &e))?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| io_error(path, &e))?;
    if bytes.len() as u64 > limit {
        return Err(InputError::invalid(path, format!("file is larger than the limit of {limit} bytes")));
    }
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..offset]).into_owned();
        InputError::at_offset(path, &text, offset, "file is not valid UTF-8 text")
    })
}

pub fn io_error(path: &Path, e: &std::io::Error) -> InputError {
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
    fn display_names_file_line_and_column() {
        let e = InputError::at_offset(Path::new("a.toml"), "x\ny = ", 4, "bad");
        assert_eq!(e.to_string(), "a.toml:2:3: bad");
    }
}
