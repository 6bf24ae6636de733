//! Demonstration files (`demos/*.csv`): one row per control step,
//!
//! ```text
//! t,x_cm,y_cm,heading_deg,s_left,s_front,s_right,theta_deg,action_deg,mode
//! ```
//!
//! `s_*` are the raw grouped IR values (Eq. 7), `theta_deg` the goal angle and
//! `action_deg` the supervisor's rotation, both in the controller convention (positive
//! clockwise); `mode` is `avoid` or `seek`. A file may start with a stamp, a comment line
//! saying what it was recorded in ([`Stamp`]):
//!
//! ```text
//! # sfsl 0.1.0 demonstrations; world 0123456789abcdef; arena training; teacher careful
//! ```
//!
//! so that learning from it in another world (another sensor range, another step: the
//! robot's and the sensors' keys) is said, not silent. Lines starting with `#` are comments. Writing appends and flushes each row as it
//! is made, so a killed process loses no row it reported as written. Reading checks the
//! header and every row and names the file and line of the first bad one.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::config::RowSelection;
use crate::control::MAX_ROTATION_DEG;
use crate::control::behaviour::Behaviour;
use crate::error::{Error, InputError, ValueError, io_error};
use crate::files::regular_file;
use crate::learn::Pair;
use crate::sim::Pose;
use crate::sim::ir::Groups;
use crate::sim::ir::{GROUPS, IR_MAX};
use crate::task::Observation;
use std::sync::LazyLock;

/// The columns: the pose, then one `s_NAME` per sensor group of Eq. 7 ([`GROUPS`]'s
/// order), the goal angle, the command and the mode.
pub static HEADER: LazyLock<Vec<String>> = LazyLock::new(|| {
    let pose = ["t", "x_cm", "y_cm", "heading_deg"].map(String::from);
    let groups = GROUPS.iter().map(|g| format!("s_{}", g.name));
    pose.into_iter().chain(groups).chain(["theta_deg", "action_deg", "mode"].map(String::from)).collect()
});

/// The numeric columns before the groups' (t, x, y, heading).
const POSE_COLUMNS: usize = 4;

/// Largest demonstration file read.
pub const MAX_DEMO_BYTES: u64 = 64 << 20;
/// Most rows read (the paper used 1200 pairs).
pub const MAX_DEMO_ROWS: usize = 500_000;

/// One recorded control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoRow {
    /// The row's index in the drive.
    pub t: f64,
    /// The robot's x (cm).
    pub x_cm: f64,
    /// The robot's y (cm).
    pub y_cm: f64,
    /// Its heading (degrees, counter-clockwise from +x).
    pub heading_deg: f64,
    /// The groups of Eq. 7 it sensed.
    pub groups: Groups,
    /// The goal angle (degrees, + to the right).
    pub theta_deg: f64,
    /// The command it was given (degrees, + clockwise).
    pub action_deg: f64,
    /// The subsumption's pick for the reading.
    pub mode: Behaviour,
}

impl DemoRow {
    /// Row `t` of a drive: the robot at `pose` saw `obs` and was given `action_deg`.
    pub fn new(t: usize, pose: Pose, obs: &Observation, action_deg: f64) -> DemoRow {
        DemoRow {
            t: t as f64,
            x_cm: pose.x,
            y_cm: pose.y,
            heading_deg: pose.heading.to_degrees(),
            groups: obs.groups,
            theta_deg: obs.theta_deg,
            action_deg,
            mode: obs.behaviour,
        }
    }

    /// The row as a demonstration pair.
    pub fn pair(&self) -> Pair {
        Pair { groups: self.groups, theta_deg: self.theta_deg, action_deg: self.action_deg }
    }

    /// The row's columns, every number in the shortest form that reads back as the same
    /// binary value (`{}` of an `f64`): a recording is what the learner used, not a
    /// rounding of it (a θ of 1e-4 written as 0.000 moves a pair to another rule).
    fn fields(&self) -> Vec<String> {
        let pose = [self.t, self.x_cm, self.y_cm, self.heading_deg].map(|v| v.to_string());
        let groups = self.groups.values().map(|v| v.to_string());
        let rest = [self.theta_deg.to_string(), self.action_deg.to_string(), self.mode.as_str().to_string()];
        pose.into_iter().chain(groups).chain(rest).collect()
    }
}

/// Writes rows to a demonstration file.
///
/// A recording ([`DemoWriter::create`], [`DemoWriter::append`]) flushes each row as it is
/// made, so a killed process loses no row it showed, and holds an exclusive lock on the
/// file, so a second recorder on the same file is refused instead of interleaving rows.
/// A generated file ([`DemoWriter::replace`]) is written to a temporary file beside the
/// target and renamed into place by [`DemoWriter::finish`]: a run that fails leaves the
/// target as it was.
#[derive(Debug)]
pub struct DemoWriter {
    out: csv::Writer<File>,
    path: PathBuf,
    rows: usize,
    /// The temporary file that [`DemoWriter::finish`] renames to `path`.
    temp: Option<tempfile::TempPath>,
}

fn csv_writer(file: File) -> csv::Writer<File> {
    csv::WriterBuilder::new().has_headers(false).from_writer(file)
}

fn create_parent(path: &Path) -> Result<(), Error> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the directory", e))?;
    }
    Ok(())
}

/// Takes the exclusive lock of a recording.
fn lock(file: &File, path: &Path) -> Result<(), Error> {
    match file.try_lock() {
        Ok(()) => Ok(()),
        Err(std::fs::TryLockError::WouldBlock) => {
            Err(InputError::invalid(path, "is being recorded by another sfsl (the file is locked); pick another --out")
                .into())
        }
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(path, "lock", e)),
    }
}

/// What a demonstration file says it was recorded in: the hash of its world (the robot
/// and the sensors, [`crate::config::Config::world_hash`]), and the arena and teacher
/// when given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stamp {
    /// The world's hash (robot and sensors).
    pub config: String,
    /// The arena's name.
    pub arena: Option<String>,
    /// Who drove: a person at the keys (`teleop`), or a teacher's name.
    pub teacher: Option<String>,
}

impl Stamp {
    /// The stamp of a recording made under `cfg` in `arena` by `teacher`.
    pub fn new(cfg: &crate::config::Config, arena: &str, teacher: &str) -> Result<Stamp, ValueError> {
        Ok(Stamp { config: cfg.world_hash()?, arena: Some(arena.to_string()), teacher: Some(teacher.to_string()) })
    }

    /// The comment line (without its line end).
    pub fn line(&self) -> String {
        let mut l = format!("# sfsl {} demonstrations; world {}", env!("CARGO_PKG_VERSION"), self.config);
        if let Some(a) = &self.arena {
            l += &format!("; arena {}", crate::error::shown(a));
        }
        if let Some(t) = &self.teacher {
            l += &format!("; teacher {}", crate::error::shown(t));
        }
        l
    }

    /// The stamp of a comment line, if it is one.
    pub fn parse(line: &str) -> Option<Stamp> {
        let rest = line.strip_prefix("# sfsl ")?;
        let mut s = Stamp { config: String::new(), arena: None, teacher: None };
        for part in rest.split("; ") {
            match part.split_once(' ') {
                Some(("world", v)) => s.config = v.trim().to_string(),
                Some(("arena", v)) => s.arena = Some(v.trim().to_string()),
                Some(("teacher", v)) => s.teacher = Some(v.trim().to_string()),
                _ => {}
            }
        }
        (!s.config.is_empty()).then_some(s)
    }
}

/// The stamp of the file at `path` (its first line), None when it has none.
pub fn stamp_of(path: &Path) -> Option<Stamp> {
    let f = File::open(path).ok()?;
    let mut first = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(f.take(4096)), &mut first).ok()?;
    Stamp::parse(first.trim_end())
}

impl DemoWriter {
    /// Creates the recording `path` (truncating), locks it and writes the header.
    pub fn create(path: &Path) -> Result<DemoWriter, Error> {
        Self::create_stamped(path, None)
    }

    /// [`DemoWriter::create`] with a stamp line before the header.
    pub fn create_stamped(path: &Path, stamp: Option<&Stamp>) -> Result<DemoWriter, Error> {
        create_parent(path)?;
        let file = OpenOptions::new().create(true).append(true).open(path).map_err(|e| Error::io(path, "create", e))?;
        lock(&file, path)?;
        file.set_len(0).map_err(|e| Error::io(path, "create", e))?;
        let mut w = DemoWriter { out: csv_writer(file), path: path.to_path_buf(), rows: 0, temp: None };
        w.header(stamp)?;
        Ok(w)
    }

    /// Opens the recording `path` for appending (locked) after checking its header and
    /// every row; creates it when it does not exist. Returns the writer and the rows
    /// already there.
    pub fn append(path: &Path) -> Result<(DemoWriter, Vec<DemoRow>), Error> {
        if !path.exists() {
            return Ok((Self::create(path)?, Vec::new()));
        }
        regular_file(path)?;
        let opened = |e| Error::io(path, "open for appending", e);
        let mut file = OpenOptions::new().append(true).open(path).map_err(opened)?;
        lock(&file, path)?;
        let rows = read(path)?;
        // A file cut mid-row (a crash) gets its line ended before new rows.
        let len = file.metadata().map_err(opened)?.len();
        if len > 0 {
            let mut last = [0u8; 1];
            let mut f = File::open(path).map_err(opened)?;
            std::io::Seek::seek(&mut f, std::io::SeekFrom::End(-1)).map_err(opened)?;
            f.read_exact(&mut last).map_err(opened)?;
            if last[0] != b'\n' {
                file.write_all(b"\n").map_err(|e| Error::io(path, "write", e))?;
            }
        }
        let n = rows.len();
        Ok((DemoWriter { out: csv_writer(file), path: path.to_path_buf(), rows: n, temp: None }, rows))
    }

    /// A new file for `path`, written beside it and renamed into place by
    /// [`DemoWriter::finish`]. An existing regular file is refused unless `force`.
    pub fn replace(path: &Path, force: bool, stamp: Option<&Stamp>) -> Result<DemoWriter, Error> {
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => {
                return Err(Error::io(
                    path,
                    "write",
                    std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory"),
                ));
            }
            Ok(m) if m.is_file() && !force => {
                return Err(InputError::invalid(path, "exists; pass --force to replace it").into());
            }
            _ => {}
        }
        let (file, temp) = crate::files::temp_beside(path)?.into_parts();
        let mut w = DemoWriter { out: csv_writer(file), path: path.to_path_buf(), rows: 0, temp: Some(temp) };
        w.header(stamp)?;
        Ok(w)
    }

    fn header(&mut self, stamp: Option<&Stamp>) -> Result<(), Error> {
        if let Some(s) = stamp {
            self.out.flush().map_err(|e| Error::io(&self.path, "write", e))?;
            let line = s.line() + "\n";
            let mut f: &File = self.out.get_ref();
            f.write_all(line.as_bytes()).map_err(|e| Error::io(&self.path, "write", e))?;
        }
        self.out.write_record(HEADER.iter()).map_err(|e| csv_write(&self.path, e))?;
        self.out.flush().map_err(|e| Error::io(&self.path, "write", e))
    }

    /// Writes one row; a recording flushes it to the operating system at once.
    pub fn write(&mut self, row: &DemoRow) -> Result<(), Error> {
        self.out.write_record(row.fields()).map_err(|e| csv_write(&self.path, e))?;
        if self.temp.is_none() {
            self.out.flush().map_err(|e| Error::io(&self.path, "write", e))?;
        }
        self.rows += 1;
        Ok(())
    }

    /// Ends the file: flushes it and, for [`DemoWriter::replace`], renames it into place
    /// (or, when the target is a device or a FIFO, copies it there).
    pub fn finish(mut self) -> Result<(), Error> {
        self.out.flush().map_err(|e| Error::io(&self.path, "write", e))?;
        let Some(temp) = self.temp.take() else { return Ok(()) };
        if std::fs::metadata(&self.path).is_ok_and(|m| !m.is_file()) {
            let bytes = std::fs::read(&temp).map_err(|e| Error::io(&self.path, "write", e))?;
            return crate::files::write_atomic(&self.path, &bytes);
        }
        if let Ok(f) = std::fs::File::open(&temp) {
            crate::files::readable(&f);
        }
        temp.persist(&self.path).map_err(|e| Error::io(&self.path, "write", e.error))
    }

    /// Rows in the file, those there before included.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Reads and validates a demonstration file.
pub fn read(path: &Path) -> Result<Vec<DemoRow>, InputError> {
    let meta = regular_file(path)?;
    if meta.len() > MAX_DEMO_BYTES {
        return Err(InputError::invalid(path, format!("file is larger than the limit of {MAX_DEMO_BYTES} bytes")));
    }
    let file = File::open(path).map_err(|e| io_error(path, &e))?;
    parse(path, file.take(MAX_DEMO_BYTES + 1))
}

fn csv_write(path: &Path, e: csv::Error) -> Error {
    let source = match e.into_kind() {
        csv::ErrorKind::Io(io) => io,
        other => std::io::Error::other(format!("{other:?}")),
    };
    Error::io(path, "write", source)
}

/// The demonstration pairs of `rows` that the initialisation and the least-squares fit
/// use: the avoid rows (the avoidance module's), or every row on request.
pub fn pairs(rows: &[DemoRow], selection: RowSelection) -> Vec<Pair> {
    rows.iter().filter(|r| selection == RowSelection::All || r.mode == Behaviour::Avoid).map(DemoRow::pair).collect()
}

/// A new recording's path under `dir`, named by the UTC time: `teleop-YYYY-MM-DD-HHMMSS.csv`,
/// with a counter when that name is taken.
pub fn new_recording_path(dir: &Path) -> PathBuf {
    let now = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
    // 2026-12-13T10:15:02Z -> 2026-12-13-101502
    let stamp: String = now.trim_end_matches('Z').replacen('T', "-", 1).chars().filter(|&c| c != ':').collect();
    let mut p = dir.join(format!("teleop-{stamp}.csv"));
    let mut k = 2;
    while p.exists() {
        p = dir.join(format!("teleop-{stamp}-{k}.csv"));
        k += 1;
    }
    p
}

fn csv_io(path: &Path, e: csv::Error) -> InputError {
    let line = e.position().map(|p| p.line() as usize);
    let message = match e.into_kind() {
        csv::ErrorKind::Io(io) => return io_error(path, &io),
        csv::ErrorKind::Utf8 { .. } => "line is not valid UTF-8".to_string(),
        other => format!("{other:?}"),
    };
    InputError { path: path.to_path_buf(), line, column: None, message }
}

/// Parses demonstration text from a reader; `path` names the source in messages.
pub fn parse<R: Read>(path: &Path, reader: R) -> Result<Vec<DemoRow>, InputError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let mut record = csv::StringRecord::new();
    let mut rows = Vec::new();
    let mut header_seen = false;
    loop {
        match rdr.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_io(path, e)),
        }
        let n = record.position().map_or(0, |p| p.line() as usize);
        if !header_seen {
            header_seen = true;
            if !record.iter().eq(HEADER.iter().map(String::as_str)) {
                let found = record.iter().collect::<Vec<_>>().join(",");
                return Err(InputError::at_line(
                    path,
                    n,
                    format!("header must be `{}`, found `{}`", HEADER.join(","), crate::error::shown(&found)),
                ));
            }
            continue;
        }
        if record.len() == 1 && record[0].is_empty() {
            continue;
        }
        if rows.len() >= MAX_DEMO_ROWS {
            return Err(InputError::at_line(path, n, format!("more than {MAX_DEMO_ROWS} rows")));
        }
        rows.push(parse_row(&record).map_err(|m| InputError::at_line(path, n, m))?);
    }
    if !header_seen {
        return Err(InputError::invalid(path, format!("file is empty; expected the header `{}`", HEADER.join(","))));
    }
    Ok(rows)
}

fn parse_row(record: &csv::StringRecord) -> Result<DemoRow, ValueError> {
    let cols: Vec<&str> = record.iter().collect();
    if cols.len() != HEADER.len() {
        return Err(format!("expected {} columns, found {}", HEADER.len(), cols.len()).into());
    }
    // Every column but the mode is a finite number.
    let mut v = vec![0.0f64; HEADER.len() - 1];
    for (k, x) in v.iter_mut().enumerate() {
        *x = cols[k].parse().map_err(|_| {
            format!("column {} (`{}`) is not a number: `{}`", k + 1, HEADER[k], crate::error::shown(cols[k]))
        })?;
        if !x.is_finite() {
            return Err(format!(
                "column {} (`{}`) is not finite: `{}`",
                k + 1,
                HEADER[k],
                crate::error::shown(cols[k])
            )
            .into());
        }
    }
    let mut groups = Groups::default();
    for (k, g) in GROUPS.iter().enumerate() {
        let x = v[POSE_COLUMNS + k];
        if !(0.0..=IR_MAX).contains(&x) {
            return Err(format!("s_{} = {x} is outside [0, {IR_MAX}]", g.name).into());
        }
        (g.set)(&mut groups, x);
    }
    let (theta_deg, action_deg) = (v[POSE_COLUMNS + GROUPS.len()], v[POSE_COLUMNS + GROUPS.len() + 1]);
    if !(-180.0..=180.0).contains(&theta_deg) {
        return Err(format!("theta_deg = {theta_deg} is outside [-180, 180]").into());
    }
    if !(-MAX_ROTATION_DEG..=MAX_ROTATION_DEG).contains(&action_deg) {
        return Err(format!("action_deg = {action_deg} is outside [-{MAX_ROTATION_DEG}, {MAX_ROTATION_DEG}]").into());
    }
    let mode = match cols[HEADER.len() - 1] {
        "avoid" => Behaviour::Avoid,
        "seek" => Behaviour::Seek,
        other => {
            return Err(format!("mode must be `avoid` or `seek`, found `{}`", crate::error::shown(other)).into());
        }
    };
    Ok(DemoRow { t: v[0], x_cm: v[1], y_cm: v[2], heading_deg: v[3], groups, theta_deg, action_deg, mode })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Vec<DemoRow>, InputError> {
        parse(Path::new("d.csv"), text.as_bytes())
    }

    const H: &str = "t,x_cm,y_cm,heading_deg,s_left,s_front,s_right,theta_deg,action_deg,mode\n";

    #[test]
    fn good_rows_parse() {
        let rows = p(&format!("{H}0,10,20,90,0,150,0,12.5,-45,avoid\n1,10,21,90,0,0,0,3,3,seek\n")).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].groups.front, 150.0);
        assert_eq!(rows[0].mode, Behaviour::Avoid);
        assert_eq!(rows[1].action_deg, 3.0);
    }

    #[test]
    fn each_bad_row_names_its_line() {
        let cases = [
            ("0,10,20,90,0,150,0,12.5,-45\n", "columns"),
            ("0,10,20,90,0,abc,0,12.5,-45,avoid\n", "not a number"),
            ("0,10,20,90,0,NaN,0,12.5,-45,avoid\n", "not finite"),
            ("0,10,20,90,0,inf,0,12.5,-45,avoid\n", "not finite"),
            ("0,10,20,90,0,3600,0,12.5,-45,avoid\n", "s_front"),
            ("0,10,20,90,-1,0,0,12.5,-45,avoid\n", "s_left"),
            ("0,10,20,90,0,0,0,190,-45,avoid\n", "theta_deg"),
            ("0,10,20,90,0,0,0,10,46,avoid\n", "action_deg"),
            ("0,10,20,90,0,0,0,10,4,dodge\n", "mode"),
        ];
        for (row, what) in cases {
            let text = format!("{H}0,1,1,0,0,0,0,0,0,seek\n{row}");
            let e = p(&text).unwrap_err();
            assert_eq!(e.line, Some(3), "{row}: {e}");
            assert!(e.message.contains(what), "{row}: {e}");
            assert!(e.to_string().starts_with("d.csv:3: "), "{e}");
        }
    }

    #[test]
    fn header_is_checked() {
        let e = p("t,x,y\n").unwrap_err();
        assert_eq!(e.line, Some(1));
        assert!(e.message.contains("header"));
        assert!(p("").unwrap_err().message.contains("empty"));
        assert_eq!(p(H).unwrap().len(), 0);
    }

    #[test]
    fn long_lines_and_binary_are_rejected() {
        let e = p(&format!("{H}{}\n", "1".repeat(100_000))).unwrap_err();
        assert!(e.message.contains("columns"), "{e}");
        assert_eq!(e.line, Some(2));
        let mut bytes = H.as_bytes().to_vec();
        bytes.extend_from_slice(&[0xff, 0xfe, b'\n']);
        let e = parse(Path::new("d.csv"), &bytes[..]).unwrap_err();
        assert!(e.message.contains("UTF-8"));
    }

    #[test]
    fn writer_round_trips_and_appends() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/demo.csv");
        let row = DemoRow {
            t: 0.0,
            x_cm: 10.0,
            y_cm: 20.0,
            heading_deg: 90.0,
            groups: Groups { left: 1.0, front: 200.0, right: 3.0 },
            theta_deg: -12.0,
            action_deg: 30.0,
            mode: Behaviour::Avoid,
        };
        let mut w = DemoWriter::create(&path).unwrap();
        w.write(&row).unwrap();
        drop(w);
        let (mut w, old) = DemoWriter::append(&path).unwrap();
        assert_eq!(old.len(), 1);
        assert_eq!(old[0], row);
        w.write(&DemoRow { t: 1.0, ..row }).unwrap();
        assert_eq!(w.rows(), 2);
        let back = read(&path).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[1].t, 1.0);
        let e = DemoWriter::append(dir.path()).unwrap_err();
        assert!(e.to_string().contains("directory") && e.exit_code() == 2, "{e}");
    }

    #[test]
    fn recording_names_carry_the_utc_time_and_never_clash() {
        let dir = tempfile::tempdir().unwrap();
        let a = new_recording_path(dir.path());
        let name = a.file_name().unwrap().to_string_lossy().into_owned();
        // teleop-YYYY-MM-DD-HHMMSS.csv
        assert_eq!(name.len(), "teleop-2026-12-13-101502.csv".len(), "{name}");
        assert!(name.starts_with("teleop-20") && name.ends_with(".csv"), "{name}");
        assert!(name[7..24].chars().all(|c| c.is_ascii_digit() || c == '-'), "{name}");
        std::fs::write(&a, "").unwrap();
        let b = new_recording_path(dir.path());
        assert_ne!(a, b);
    }
}

#[cfg(test)]
mod round_trip {
    use super::*;
    use proptest::prelude::*;

    /// A number of a column's range, or one a hair from zero (where rounding moved a θ
    /// into another rule's membership).
    fn near_zero_or(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
        prop_oneof![lo..=hi, -1e-6..1e-6f64, Just(-0.0)]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

        /// What a recording writes reads back as the same binary values, so learning from
        /// the file is learning from what the workbench used.
        #[test]
        fn a_written_row_reads_back_bit_for_bit(
            t in 0u32..1_000_000,
            x in 0.0..=120.0f64,
            y in 0.0..=80.0f64,
            heading in -180.0..=180.0f64,
            ir in [0.0..=IR_MAX, 0.0..=IR_MAX, 0.0..=IR_MAX],
            theta in near_zero_or(-180.0, 180.0),
            action in near_zero_or(-MAX_ROTATION_DEG, MAX_ROTATION_DEG),
            avoid in any::<bool>(),
        ) {
            let row = DemoRow {
                t: f64::from(t),
                x_cm: x,
                y_cm: y,
                heading_deg: heading,
                groups: Groups { left: ir[0], front: ir[1], right: ir[2] },
                theta_deg: theta,
                action_deg: action,
                mode: if avoid { Behaviour::Avoid } else { Behaviour::Seek },
            };
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("r.csv");
            let mut w = DemoWriter::create(&path).unwrap();
            w.write(&row).unwrap();
            drop(w);
            let back = read(&path).unwrap();
            prop_assert_eq!(back.len(), 1);
            let bits = |r: &DemoRow| {
                let g = r.groups.values();
                [r.t, r.x_cm, r.y_cm, r.heading_deg, g[0], g[1], g[2], r.theta_deg, r.action_deg].map(f64::to_bits)
            };
            prop_assert_eq!(bits(&back[0]), bits(&row));
            prop_assert_eq!(back[0].mode, row.mode);
        }
    }
}
