//! `sfsl --batch`: the paper's experiment headless, Table 1 on stdout; and `sfsl` alone,
//! the workbench on the shipped defaults (the same flags name its inputs).

use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;

use sfsl::agent::Method;
use sfsl::experiment::{Keep, SaveControllers, run_batch};
use sfsl::files::{IoPath, Role};
use sfsl::report::{self, Report};
use sfsl::sim::Arena;

use super::args::{ExpArgs, parse_range};
use super::{CliError, Invocation, Run, io, note, out, progress_bar};

/// The top level's flags: `--batch` and the experiment's, or the workbench's inputs.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// Run the paper's experiment headless and print Table 1.
    #[arg(long)]
    pub batch: bool,
    #[command(flatten)]
    pub exp: ExpArgs,
    /// Independent runs per method (30 take about half a second).
    #[arg(long, default_value_t = sfsl::experiment::DEFAULT_RUNS, requires = "batch", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub runs: u32,
    /// Write the results as JSON (runs and means).
    #[arg(long, value_name = "PATH", requires = "batch")]
    pub json: Option<PathBuf>,
    /// Write results.json (with per-episode series), report.md and the SVG figures here.
    #[arg(long, value_name = "DIR", requires = "batch")]
    pub out: Option<PathBuf>,
    /// Compute only runs A..B (0-based, end excluded) of the batch; `sfsl merge` joins slices.
    #[arg(long, value_name = "A..B", requires = "batch", value_parser = parse_range)]
    pub run_range: Option<(u32, u32)>,
    /// Print each test route's straight line, path, encoder distance and turns after Table 1.
    #[arg(long, requires = "batch")]
    pub routes: bool,
    /// Which runs' controllers --out writes to DIR/controllers/METHOD-seedS.toml.
    #[arg(long, value_enum, value_name = "WHICH", default_value = "first", requires = "out")]
    pub save_controllers: SaveControllers,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = self.exp.paths();
        v.extend(self.json.iter().map(|p| io("--json", p, Role::OutFile)));
        v.extend(self.out.iter().map(|p| io("--out", p, Role::OutDir)));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        if self.batch { batch(self) } else { super::workbench::open_default(self.exp) }
    }
}

fn batch(a: Args) -> Result<(), CliError> {
    if let Some(p) = &a.json {
        sfsl::files::check_file_target(p)?;
    }
    if let Some(d) = &a.out {
        super::check_out_dir(d)?;
    }
    let methods = a.exp.methods_or(&Method::DEFAULT);
    let inputs = a.exp.load(&methods)?;
    super::warn_arenas(&inputs);
    let exp = inputs.experiment(inputs.cfg.clone(), None);
    let (first, runs) = match a.run_range {
        Some((s, e)) => (s, e - s),
        None => (0, a.runs),
    };
    a.exp.check_seeds(first + runs)?;
    super::warn_long(&inputs, u64::from(runs) * methods.len() as u64);
    let t = Instant::now();
    let pb = progress_bar(u64::from(runs) * methods.len() as u64, "batch", "runs");
    let keep = Keep {
        report: a.out.is_some(),
        controllers: if a.out.is_some() { a.save_controllers } else { SaveControllers::None },
    };
    let result = run_batch(&exp, &methods, a.exp.seed, first, runs, keep, &|| pb.inc(1))?;
    pb.finish_and_clear();
    let elapsed = t.elapsed().as_secs_f64();
    let mut report = Report::new(&exp, &result, &inputs.labels);
    // The demonstrations as a controller on their own, beside the learners: `init` and
    // `lse` tested (no learning) over the same runs, unless the batch ran them itself.
    let tested = |m: Method| methods.contains(&m);
    if methods.iter().any(|m| m.supervised()) && !(tested(Method::INIT) && tested(Method::LSE)) {
        let both = [Method::INIT, Method::LSE];
        report.set_teacher(&run_batch(&exp, &both, a.exp.seed, first, runs, Keep::SUMMARY, &|| {})?);
    }
    if let Some(path) = &a.json {
        report::write_json(path, &report.compact_json())?;
    }
    if let Some(dir) = &a.out {
        let tests: Vec<&Arena> = inputs.tests.iter().map(|a| a.as_ref()).collect();
        let files = report::write_report_dir(dir, &report, &tests, report::controller_files(&result)?)?;
        note(&format!("wrote {} in {}", report::listing(&files), dir.display()));
    }
    out(&report::table(&report))?;
    if a.routes {
        let (r, g) = (exp.cfg.robot.radius_cm, exp.cfg.protocol.goal_radius_cm);
        let clear: Vec<_> = inputs.tests.iter().map(|a| sfsl::sim::route_length::route_lengths(a, r, g)).collect();
        out(&report::route_table(&result, exp.cfg.robot.encoder_reading, &clear))?;
    }
    note(&format!(
        "{} runs of {} methods in {:.2} s on {} threads",
        runs,
        methods.len(),
        elapsed,
        rayon::current_num_threads()
    ));
    Ok(())
}
