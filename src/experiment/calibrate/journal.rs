//! A calibration's running state, `calibration.jsonl`: a first line with the format's
//! version and the calibration's key, then one evaluation a line, appended as each is
//! made. Saving is linear in the budget (the whole state was rewritten after every
//! evaluation: 94 s of writing for a budget of 4,000 on a tiny configuration). A kill
//! mid-line leaves a last line without its line break, which loading drops: what was
//! saved before it is whole. A finished calibration writes `calibration.json` (the
//! whole state, read back by `--resume` too) and removes the journal.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{CalibrationState, Evaluation, StateKey};
use crate::error::{Error, InputError};

/// The journal's name in a calibration's `--out`.
pub const JOURNAL: &str = "calibration.jsonl";

/// The state's format: 3 since the routes term of the objective (2 brought the journal; 1
/// was one JSON document rewritten whole).
pub const STATE_SCHEMA: u32 = 3;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    schema: u32,
    key: StateKey,
}

/// Appends a calibration's evaluations to its journal.
pub struct Journal {
    path: PathBuf,
    file: Option<std::fs::File>,
    written: usize,
}

impl Journal {
    /// A journal at `path`, written whole (atomically) at its first save and appended to
    /// after.
    pub fn new(path: &Path) -> Journal {
        Journal { path: path.to_path_buf(), file: None, written: 0 }
    }

    /// Saves `state`: the evaluations not yet in the journal, one line each.
    pub fn save(&mut self, state: &CalibrationState) -> Result<(), Error> {
        let path = &self.path;
        match &mut self.file {
            None => {
                let mut bytes = line(path, &Header { schema: state.schema, key: state.key.clone() })?;
                for e in &state.evaluations {
                    bytes.extend(line(path, e)?);
                }
                crate::files::write_atomic(path, &bytes)?;
                let f = std::fs::OpenOptions::new().append(true).open(path).map_err(|e| Error::io(path, "open", e))?;
                self.file = Some(f);
            }
            Some(f) => {
                let mut bytes = Vec::new();
                for e in &state.evaluations[self.written..] {
                    bytes.extend(line(path, e)?);
                }
                f.write_all(&bytes).and_then(|()| f.flush()).map_err(|e| Error::io(path, "write", e))?;
            }
        }
        self.written = state.evaluations.len();
        Ok(())
    }
}

/// `v` as one line of JSON.
fn line(path: &Path, v: &impl Serialize) -> Result<Vec<u8>, Error> {
    let mut b = serde_json::to_vec(v).map_err(|e| Error::io(path, "write", e.into()))?;
    b.push(b'\n');
    Ok(b)
}

/// The state a journal holds: its header and every whole line (a last line a kill cut
/// short is dropped). A line that is whole and not an evaluation is refused with its
/// number.
pub fn load_journal(path: &Path) -> Result<CalibrationState, InputError> {
    let text = crate::files::read_text_with_limit(path, crate::files::MAX_RESULTS_BYTES)?;
    let whole = match text.rfind('\n') {
        Some(end) => &text[..=end],
        None => "",
    };
    let mut lines = whole.lines().enumerate();
    let Some((_, first)) = lines.next() else {
        return Err(InputError::invalid(path, "holds no whole first line: not a calibration's journal"));
    };
    let header: Header = serde_json::from_str(first)
        .map_err(|e| InputError::at_line(path, 1, format!("not a calibration's journal: {e}")))?;
    let mut evaluations = Vec::new();
    for (i, l) in lines {
        let e: Evaluation =
            serde_json::from_str(l).map_err(|e| InputError::at_line(path, i + 1, format!("not an evaluation: {e}")))?;
        evaluations.push(e);
    }
    Ok(CalibrationState { schema: header.schema, key: header.key, evaluations })
}
