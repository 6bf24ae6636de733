//! `sfsl calibrate`: the model's open choices searched to bring FSL's row to the
//! paper's. The search, its state file and its report are the library's
//! ([`sfsl::experiment::calibrate`], [`sfsl::report::calibration_files`]); here are the
//! flags, the progress bar and the printing.

use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;

use sfsl::experiment::{
    CalibrationSettings, CalibrationSpec, CalibrationState, Evaluation, Inputs, JOURNAL, Journal, Phase, Space,
};
use sfsl::files::{IoPath, Role};
use sfsl::report;

use super::args::Setup;
use super::{CliError, Invocation, Run, bad_flag, io, note, out, progress_bar};

/// `sfsl calibrate`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The search space (TOML: the keys, their ranges and scales, the target, the weights).
    #[arg(long, value_name = "FILE")]
    space: PathBuf,
    #[command(flatten)]
    settings: CalibrationSettings,
    #[command(flatten)]
    setup: Setup,
    /// Where paper-fsl.toml, trace.csv, calibration.json, convergence.svg and report.md go.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Go on from DIR/calibration.json (what an interrupted calibration saved).
    #[arg(long)]
    resume: bool,
    /// Pause after N new evaluations, the state saved for `--resume` (a calibration in
    /// slices of a cluster's time limit).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    stop_after: Option<u32>,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = vec![io("--space", &self.space, Role::Input)];
        v.extend(self.setup.paths());
        v.push(io("--out", &self.out, Role::OutDir));
        v
    }

    /// The search, saved after every evaluation to DIR/calibration.json, then the
    /// directory's files. The command recorded in them leaves out `--resume`, `--stop-after`
    /// and `--out`, so a resumed calibration writes what one that never stopped writes,
    /// wherever.
    fn run(self, how: &Invocation) -> Result<(), CliError> {
        let dir = &self.out;
        sfsl::files::check_dir_target(dir)?;
        let space = Space::load(&self.space)?;
        let inputs = Inputs::load(&self.setup.sources(None), false)?;
        super::warn_arenas(&inputs);
        let spec = CalibrationSpec { inputs: &inputs, space: &space, settings: self.settings };
        spec.check()?;
        let s = &self.settings;
        let runs = u64::from(s.runs)
            * (u64::from(s.budget) + u64::from(s.noise_blocks) + u64::from(s.finalists * s.final_factor));
        super::warn_long(&inputs, runs);
        let journal_path = dir.join(JOURNAL);
        let saved = if self.resume {
            let (state, path) = CalibrationState::load_from(dir, report::CALIBRATION_STATE)?;
            // Another calibration's state is told as such by the search; this one's is
            // checked here, where the file is known.
            if state.key == spec.key()? {
                state.check(&space).map_err(|m| sfsl::error::InputError::invalid(&path, m))?;
            }
            Some(state)
        } else if journal_path.exists() {
            // A paused or killed calibration is not replaced without a word.
            return Err(bad_flag(
                "--resume",
                format!(
                    "{} holds an unfinished calibration: --resume goes on from it; remove it to start over",
                    journal_path.display()
                ),
            ));
        } else {
            None
        };
        std::fs::create_dir_all(dir).map_err(|e| sfsl::error::Error::io(dir, "create", e))?;
        let mut journal = Journal::new(&journal_path);
        let command = how.recorded(&["out", "resume", "stop_after"]);
        let pb = progress_bar(spec.total() as u64, "calibrate", "evaluations");
        let best = std::sync::Mutex::new(f64::INFINITY);
        let progress = |e: &Evaluation| {
            if let Ok(mut b) = best.lock()
                && e.phase == Phase::Search
                && e.terms.total < *b
            {
                *b = e.terms.total;
                pb.set_message(format!("calibrate (best J {:.3})", e.terms.total));
            }
            pb.inc(1);
        };
        let t = Instant::now();
        let stop_after = self.stop_after.map(|n| n as usize);
        let outcome = sfsl::experiment::calibrate(&spec, saved, stop_after, &progress, &mut |s| journal.save(s))?;
        pb.finish_and_clear();
        let Some(outcome) = outcome else {
            note(&format!(
                "paused after {} new evaluations, saved in {}: `--resume` goes on",
                self.stop_after.unwrap_or(0),
                journal_path.display()
            ));
            return Ok(());
        };
        let files = report::calibration_files(&space, &inputs.cfg, &outcome, &command)?;
        report::write_dir(dir, &files)?;
        // The whole state is calibration.json now; the journal would look unfinished.
        if journal_path.exists() {
            std::fs::remove_file(&journal_path).map_err(|e| sfsl::error::Error::io(&journal_path, "remove", e))?;
        }
        note(&format!(
            "wrote paper-fsl.toml, trace.csv, {}, convergence.svg and report.md in {} ({} evaluations in {:.1} s)",
            report::CALIBRATION_STATE,
            dir.display(),
            outcome.state.evaluations.len(),
            t.elapsed().as_secs_f64()
        ));
        out(&report::chosen_line(&space, &outcome))
    }
}
