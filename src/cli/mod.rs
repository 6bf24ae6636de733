//! What the subcommands share: the error every one returns ([`CliError`], mapped to its
//! exit status in one place), printing ([`out`], [`note`]), the one progress-bar style
//! ([`progress_bar`]), and the [`Run`] trait with [`execute`], which checks a command's
//! paths and holds its output directories before it runs.
//!
//! **Adding a subcommand** is one new file here and one line of `Cmd` in `main.rs`: the
//! file holds the command's `Args` (its flags, with the shared ones of [`args`]
//! flattened), the paths it reads and writes (`Run::paths`, beside the flags that name
//! them) and its `Run::run`, which calls the library and prints. Report files, state
//! files and figures are built in the library, not here.
//!
//! Output files are written before anything is printed, so they exist whatever happens
//! to stdout; a closed stdout (`| head`) ends the printing quietly, any other failure of
//! stdout is an error (status 1); nothing here panics on a failed print.

pub mod arena;
pub mod args;
pub mod batch;
pub mod bench;
pub mod calibrate;
pub mod demo;
pub mod diff;
pub mod export;
pub mod merge;
pub mod profile;
pub mod sensitivity;
pub mod sweep;
pub mod test;
pub mod workbench;

use std::io::IsTerminal;
use std::path::Path;

use clap::ArgMatches;
use clap::parser::ValueSource;
use sfsl::error::Error;
use sfsl::files::{IoPath, Role};
use sfsl::report::ReportError;
use sfsl::tui::TuiError;

/// Every failure of the command line: the engine's, the faces' (a figure, the
/// terminal), and a check's finding; [`CliError::exit_code`] gives each its status.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The engine's: bad input (status 2) or a failed output (status 1).
    #[error(transparent)]
    Engine(#[from] Error),
    /// A report's: its files or its figures.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// The terminal's.
    #[error(transparent)]
    Tui(#[from] TuiError),
    /// A check that ran and found a problem (`sfsl arena check`): exit 1, not bad input.
    #[error("{0}")]
    Finding(String),
}

impl From<sfsl::error::InputError> for CliError {
    fn from(e: sfsl::error::InputError) -> Self {
        CliError::Engine(e.into())
    }
}

impl CliError {
    /// 2 for bad input (wherever it was found), 1 for everything else.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Engine(e) | CliError::Report(ReportError::Engine(e)) | CliError::Tui(TuiError::Engine(e)) => {
                e.exit_code()
            }
            _ => 1,
        }
    }
}

/// A flag's value that the library refused: bad input naming the flag (status 2).
pub fn bad_flag(flag: &str, why: impl Into<String>) -> CliError {
    sfsl::error::InputError::invalid(flag.as_ref(), why).into()
}

/// How a command was invoked: its name, clap's definition of it and what clap parsed
/// (for a command that records its own command line).
pub struct Invocation<'a> {
    /// The subcommand's name (`calibrate`), empty for the top level.
    pub name: &'a str,
    /// clap's definition of the (sub)command.
    pub command: &'a clap::Command,
    /// What clap parsed for it.
    pub matches: &'a ArgMatches,
}

impl Invocation<'_> {
    /// The command line that reproduces this run, made from what clap parsed: every
    /// argument with a value (given, or its default) in the order the command declares
    /// them, a flag when set, leaving out the arguments named in `leave_out` (by their
    /// ids: `out`, `resume`) that do not change the result.
    pub fn recorded(&self, leave_out: &[&str]) -> String {
        let mut line = if self.name.is_empty() { "sfsl".to_string() } else { format!("sfsl {}", self.name) };
        for arg in self.command.get_arguments() {
            let id = arg.get_id().as_str();
            if leave_out.contains(&id) || arg.is_hide_set() || id == "help" || id == "version" {
                continue;
            }
            let given =
                matches!(self.matches.value_source(id), Some(ValueSource::CommandLine | ValueSource::DefaultValue));
            if !given {
                continue;
            }
            let name = arg.get_long().map(|l| format!("--{l}"));
            if matches!(arg.get_action(), clap::ArgAction::SetTrue) {
                if self.matches.get_flag(id)
                    && let Some(n) = &name
                {
                    line += &format!(" {n}");
                }
                continue;
            }
            for v in self.matches.get_raw(id).into_iter().flatten() {
                let v = shell_word(&v.to_string_lossy());
                match &name {
                    Some(n) => line += &format!(" {n} {v}"),
                    None => line += &format!(" {v}"),
                }
            }
        }
        line
    }
}

/// `s` as one word of a shell, on one line: as it is when it needs no quoting, in single
/// quotes, or, when it holds a line break or another control character, in bash's
/// `$'...'` with the character escaped (a path with a newline once wrote TOML lines into
/// the header of paper-fsl.toml).
pub(crate) fn shell_word(s: &str) -> String {
    let plain = !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    if plain {
        return s.to_string();
    }
    if !s.chars().any(char::is_control) {
        return format!("'{}'", s.replace('\'', "'\\''"));
    }
    let mut out = String::from("$'");
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\'' => out.push_str("\\'"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('\'');
    out
}

/// A command of the binary: the paths it reads and writes, and what it does.
pub trait Run {
    /// Every path of the command with its role, for [`sfsl::files::check_io`]: checked
    /// before any work, and every output directory locked until the command ends.
    fn paths(&self) -> Vec<IoPath<'_>> {
        Vec::new()
    }

    /// Runs the command.
    fn run(self, how: &Invocation) -> Result<(), CliError>;
}

/// Checks `cmd`'s paths (no output is an input or another output), holds its output
/// directories, then runs it.
pub fn execute<C: Run>(cmd: C, how: &Invocation) -> Result<(), CliError> {
    if let Err(why) = sfsl::experiment::source_date_epoch() {
        note(&format!("warning: {why}"));
    }
    let locks = {
        let paths = cmd.paths();
        sfsl::files::check_io(&paths).map_err(Error::from)?;
        paths
            .iter()
            .filter(|p| p.role == Role::OutDir)
            .map(|p| sfsl::files::lock_dir(p.path))
            .collect::<Result<Vec<_>, Error>>()?
    };
    let r = cmd.run(how);
    drop(locks);
    r
}

/// A path of a command with its flag and role.
pub fn io<'a>(flag: &'static str, path: &'a Path, role: Role) -> IoPath<'a> {
    IoPath { flag, path, role }
}

/// Paths read, all named by one flag.
pub fn inputs<'a>(flag: &'static str, paths: impl IntoIterator<Item = &'a std::path::PathBuf>) -> Vec<IoPath<'a>> {
    paths.into_iter().map(|p| io(flag, p, Role::Input)).collect()
}

/// Prints to stdout: a closed pipe ends the output quietly (the reader wanted no more),
/// any other failure (a full disk) is an error.
pub fn out(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|()| o.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("stdout".as_ref(), "write", e).into()),
        _ => Ok(()),
    }
}

/// A line on stderr; a stderr that cannot be written is no reason to fail.
pub fn note(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{text}");
}

/// Prints the warnings of an experiment's inputs: the arenas' narrow passages, a
/// demonstration file recorded in another configuration.
pub fn warn_arenas(inputs: &sfsl::experiment::Inputs) {
    for w in sfsl::report::arena_warnings(inputs).into_iter().chain(sfsl::report::demo_warnings(inputs)) {
        note(&w);
    }
}

/// How many times the defaults' most learning steps a run (`protocol.max_episodes`
/// episodes of `protocol.max_steps`, when the streak never comes) a configuration may ask
/// before its run is timed before it starts.
const LONG_RUN_FACTOR: u64 = 100;

/// Warns before a run that may be long: when one run's learning may take more than a
/// minute if it never meets the streak (a configuration whose values are each in range,
/// a 1e-9 cm step and 1e5 episodes of 1e6 steps, once started about 11 hours a run with
/// a bar saying `eta 0s`). The time is estimated at the rate measured now, 2,000 FSL
/// control steps on this configuration and arena; `runs` runs are counted on one thread.
pub fn warn_long(inputs: &sfsl::experiment::Inputs, runs: u64) {
    let p = &inputs.cfg.protocol;
    let most = |p: &sfsl::config::ProtocolConfig| u64::from(p.max_episodes) * u64::from(p.max_steps);
    let per_run = most(p);
    if per_run <= LONG_RUN_FACTOR * most(&sfsl::config::Config::default().protocol) {
        return;
    }
    let n = 2000;
    let t = std::time::Instant::now();
    std::hint::black_box(sfsl::bench::learn_steps(&inputs.train, &inputs.cfg, n, 1));
    let rate = n as f64 / t.elapsed().as_secs_f64().max(1e-9);
    let run_s = per_run as f64 / rate;
    if run_s < 60.0 {
        return;
    }
    let time = |s: f64| humantime::format_duration(std::time::Duration::from_secs(s.min(1e15) as u64)).to_string();
    note(&format!(
        "warning: a run may learn for up to {} episodes of {} steps ({per_run} steps) if it never meets the streak: at the {:.2} M steps/s measured now, up to {} a run{}; lower protocol.max_episodes or protocol.max_steps to bound it",
        p.max_episodes,
        p.max_steps,
        rate / 1e6,
        time(run_s),
        if runs > 1 {
            format!(" and {} for its {runs} runs on one thread", time(run_s * runs as f64))
        } else {
            String::new()
        }
    ));
}

/// Checks an output directory before any work, and says on stderr when it holds an
/// earlier output of sfsl, which this run replaces (files sfsl did not write stay).
pub fn check_out_dir(dir: &Path) -> Result<(), CliError> {
    sfsl::files::check_dir_target(dir)?;
    if dir.join(sfsl::report::MANIFEST).is_file() {
        note(&format!(
            "{} holds an earlier sfsl output: its files are replaced (files sfsl did not write stay)",
            sfsl::error::path_label(dir)
        ));
    }
    Ok(())
}

/// A progress bar of `total` `unit` on stderr when it is a terminal, nothing otherwise:
/// the one style of every command.
pub fn progress_bar(total: u64, what: &str, unit: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    let template = format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, eta {{eta}}");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

/// Writes `text` as JSON text to stdout, with a line end.
pub fn out_json<T: serde::Serialize>(v: &T) -> Result<(), CliError> {
    let text = serde_json::to_string(v).map_err(|e| Error::io("stdout".as_ref(), "write", e.into()))?;
    out(&format!("{text}\n"))
}
