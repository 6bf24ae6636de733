//! The `sfsl` command line: the workbench (default), `--batch`, and the subcommands.

use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use sfsl::config::Config;
use sfsl::demo::{file as demo_file, write_demo};
use sfsl::error::InputError;
use sfsl::experiment::results::{Labels, Report, file_hash};
use sfsl::experiment::{Experiment, Method, methods, run_batch};
use sfsl::output::{write_atomic, write_report_dir};
use sfsl::sim::Arena;

#[derive(Parser, Debug)]
#[command(
    name = "sfsl",
    version,
    about = "Supervised Fuzzy Sarsa Learning on a simulated e-puck: terminal workbench and headless experiment",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    cmd: Option<Cmd>,
    #[command(flatten)]
    batch: BatchArgs,
}

#[derive(Args, Debug)]
struct Common {
    /// Model parameters (TOML; every key optional, unknown keys rejected).
    #[arg(long, value_name = "PATH")]
    config: Option<PathBuf>,
    /// Switch the IR sensor noise off.
    #[arg(long)]
    no_noise: bool,
}

/// Options of the workbench screens.
#[derive(Args, Debug)]
struct Workbench {
    /// Demonstrations to learn from when the recording has none.
    #[arg(long, value_name = "PATH", default_value = "demos/training.csv")]
    demos: PathBuf,
    /// Seed of the learning run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Test arena for `e` (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
    #[arg(long = "test-arena", value_name = "PATH")]
    test_arena: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
}

fn parse_learning_method(s: &str) -> Result<Method, String> {
    let m: Method = s.parse()?;
    if m.learns() { Ok(m) } else { Err(format!("`{m}` does not learn; pick sfsl, fsl, sfsl-p, fql, ...")) }
}

#[derive(Args, Debug)]
struct BatchArgs {
    /// Run the paper's experiment headless and print Table 1.
    #[arg(long)]
    batch: bool,
    #[command(flatten)]
    exp: ExpArgs,
    /// Independent runs per method.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    runs: u32,
    /// Write the results as JSON (runs and means).
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
    /// Write results.json (with per-episode series), report.md and the SVG figures here.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Compute only runs A..B (0-based, end excluded) of the batch; `sfsl merge` joins slices.
    #[arg(long, value_name = "A..B", value_parser = parse_range)]
    run_range: Option<(u32, u32)>,
}

/// The inputs of an experiment, shared by `--batch` and `sweep`.
#[derive(Args, Debug)]
struct ExpArgs {
    /// Training arena.
    #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
    arena: PathBuf,
    /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
    #[arg(long = "test-arena", value_name = "PATH")]
    test_arena: Vec<PathBuf>,
    /// Demonstration file.
    #[arg(long, value_name = "PATH", default_value = "demos/training.csv")]
    demos: PathBuf,
    /// Seed of the first run (run i uses seed + i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Comma-separated methods (sfsl, fsl, lse, sfsl-p, sfsl-scaled, fsl-p, sfsl-p-shuffled, fql, sfql, init);
    /// default sfsl,fsl,lse,sfsl-p (sweep: sfsl,fsl).
    #[arg(long, value_name = "LIST", value_parser = parse_methods)]
    methods: Option<MethodList>,
    #[command(flatten)]
    common: Common,
}

impl ExpArgs {
    fn methods_or(&self, default: &[Method]) -> Vec<Method> {
        self.methods.as_ref().map_or_else(|| default.to_vec(), |m| m.0.clone())
    }

    fn load(&self, methods: &[Method]) -> Result<Inputs, Failure> {
        Inputs::load(&self.arena, &self.test_arena, &self.demos, &self.common, methods.iter().any(|m| m.supervised()))
    }
}

fn parse_range(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: expected A..B, e.g. 0..10"))?;
    let a: u32 = a.trim().parse().map_err(|_| format!("`{a}` is not a run index"))?;
    let b: u32 = b.trim().parse().map_err(|_| format!("`{b}` is not a run index"))?;
    if b <= a {
        return Err(format!("`{s}`: the range is empty"));
    }
    if b - a > 100_000 {
        return Err(format!("`{s}`: at most 100000 runs"));
    }
    Ok((a, b))
}

/// A comma-separated list of methods, as one flag value.
#[derive(Debug, Clone)]
struct MethodList(Vec<Method>);

fn parse_param(s: &str) -> Result<sfsl::experiment::sweep::Param, String> {
    sfsl::experiment::sweep::parse_param(s)
}

fn parse_methods(s: &str) -> Result<MethodList, String> {
    methods::parse_list(s).map(MethodList)
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Drive the scripted supervisor and write a demonstration file.
    Demo {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Avoid rows (the paper's pairs) to record; seek rows between them are kept too.
        #[arg(long, default_value_t = 1200, value_parser = clap::value_parser!(u64).range(1..=400_000))]
        samples: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, value_name = "PATH")]
        out: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// Open the workbench in teleop: drive with the arrow keys, recording demonstrations.
    Teleop {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Recording; an existing file is appended to after its header and rows are checked.
        /// Default: a new file under demos/.
        #[arg(long, value_name = "PATH")]
        out: Option<PathBuf>,
        #[command(flatten)]
        ws: Workbench,
    },
    /// Open the workbench in live learning.
    Train {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Learning method.
        #[arg(long, default_value = "sfsl", value_parser = parse_learning_method)]
        method: Method,
        #[command(flatten)]
        ws: Workbench,
    },
    /// Join the output directories of `--batch --run-range` slices into one report.
    Merge {
        /// Slice directories (each with a results.json).
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Where to write the merged report.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Run the batch over a grid of parameters.
    Sweep {
        /// NAME=V1,V2,... (repeat for a grid): a configuration key, a short name
        /// (temperature, alpha0, gamma, tau, b, k, near_full, seek_max_turn, scaled_k) or demos.
        #[arg(long = "param", value_name = "NAME=VALUES", required = true, value_parser = parse_param)]
        params: Vec<sfsl::experiment::sweep::Param>,
        #[command(flatten)]
        exp: ExpArgs,
        /// Runs per method and cell.
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100_000))]
        runs: u32,
        /// Write sweep.md, sweep.json and a heat map per metric here.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Print control steps per second (simulation alone, and with FSL learning).
    Bench {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Control steps per timed repeat.
        #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u64).range(1000..=1_000_000_000))]
        steps: u64,
        #[command(flatten)]
        common: Common,
    },
}

/// What went wrong, and the exit status it gets.
enum Failure {
    /// Bad input (a file, a flag): status 2.
    Input(InputError),
    /// Anything else (an unwritable output...): status 1.
    Other(String),
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure::Input(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("sfsl: error: {e}");
            ExitCode::from(2)
        }
        Err(Failure::Other(e)) => {
            eprintln!("sfsl: error: {e}");
            ExitCode::from(1)
        }
    }
}

/// A default path that is relative and missing from the working directory is looked up
/// in the source tree, so `cargo run` works from any directory of the checkout.
fn resolve(p: &Path) -> PathBuf {
    if p.is_relative() && !p.exists() {
        let alt = Path::new(env!("CARGO_MANIFEST_DIR")).join(p);
        if alt.exists() {
            return alt;
        }
    }
    p.to_path_buf()
}

fn load_config(c: &Common) -> Result<Arc<Config>, Failure> {
    let mut cfg = match &c.config {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    if c.no_noise {
        cfg.sensors.noise = false;
    }
    Ok(Arc::new(cfg))
}

fn load_arena(p: &Path, cfg: &Config) -> Result<Arc<Arena>, Failure> {
    Ok(Arc::new(Arena::load(&resolve(p), cfg.robot.radius_cm)?))
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.cmd {
        Some(Cmd::Demo { arena, samples, seed, out, common }) => {
            let cfg = load_config(&common)?;
            let arena = load_arena(&arena, &cfg)?;
            let t = Instant::now();
            let s = write_demo(arena, cfg, samples as usize, seed, &out).map_err(|e| match e {
                sfsl::demo::supervisor::DemoError::Input(e) => Failure::Input(e),
                sfsl::demo::supervisor::DemoError::Write(e) => Failure::Other(e.to_string()),
            })?;
            eprintln!(
                "wrote {}: {} rows ({} avoid, {} seek), {} goals reached, {} failures, in {:.2} s",
                out.display(),
                s.rows,
                s.avoid_rows,
                s.rows - s.avoid_rows,
                s.goals,
                s.failures,
                t.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Some(Cmd::Bench { arena, json, steps, common }) => {
            let cfg = load_config(&common)?;
            let arena = load_arena(&arena, &cfg)?;
            let r = sfsl::bench::run(arena, cfg, steps, 5);
            if json {
                println!("{}", serde_json::to_string(&r).map_err(|e| Failure::Other(e.to_string()))?);
            } else {
                println!(
                    "simulation alone:        {:>12.0} control steps/s (median of {}, single thread)",
                    r.sim_steps_per_s, r.repeats
                );
                println!("simulation + FSL:        {:>12.0} control steps/s", r.learn_steps_per_s);
            }
            Ok(())
        }
        Some(Cmd::Teleop { arena, out, ws }) => {
            let out = out.unwrap_or_else(new_recording_path);
            workbench(&arena, &ws, Some(out), Method::Sfsl, false)
        }
        Some(Cmd::Train { arena, method, ws }) => workbench(&arena, &ws, None, method, true),
        Some(Cmd::Merge { dirs, out }) => merge(&dirs, &out),
        Some(Cmd::Sweep { params, exp, runs, out }) => {
            let methods = exp.methods_or(&[Method::Sfsl, Method::Fsl]);
            let inputs = exp.load(&methods)?;
            sweep(inputs, &params, &methods, exp.seed, runs, out.as_deref())
        }
        None if cli.batch.batch => batch(cli.batch),
        None => {
            let e = cli.batch.exp;
            let ws = Workbench { demos: e.demos, seed: e.seed, test_arena: e.test_arena, common: e.common };
            workbench(&e.arena, &ws, Some(new_recording_path()), Method::Sfsl, false)
        }
    }
}

/// A new file under demos/ named by the UTC date and time.
fn new_recording_path() -> PathBuf {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    let stem = format!("demos/teleop-{y:04}-{m:02}-{d:02}-{:02}{:02}{:02}", rem / 3600, rem / 60 % 60, rem % 60);
    let mut p = PathBuf::from(format!("{stem}.csv"));
    let mut k = 2;
    while p.exists() {
        p = PathBuf::from(format!("{stem}-{k}.csv"));
        k += 1;
    }
    p
}

fn default_tests(given: &[PathBuf]) -> Vec<PathBuf> {
    if given.is_empty() {
        vec![PathBuf::from("arenas/test-1.toml"), PathBuf::from("arenas/test-2.toml")]
    } else {
        given.to_vec()
    }
}

fn workbench(
    arena_path: &Path,
    ws: &Workbench,
    record: Option<PathBuf>,
    method: Method,
    learn: bool,
) -> Result<(), Failure> {
    use std::io::IsTerminal;
    let cfg = load_config(&ws.common)?;
    let arena = load_arena(arena_path, &cfg)?;
    let mut tests = Vec::new();
    for p in default_tests(&ws.test_arena) {
        tests.push(load_arena(&p, &cfg)?);
    }
    let demos_path = resolve(&ws.demos);
    if learn {
        // Check the demonstrations before the terminal is taken over.
        demo_file::read(&demos_path)?;
    }
    if !std::io::stdout().is_terminal() {
        return Err(Failure::Other("the workbench needs a terminal; use --batch for the headless experiment".into()));
    }
    let (writer, existing, label) = match &record {
        Some(p) => {
            let (w, rows) = sfsl::demo::DemoWriter::append(p)?;
            (Some(w), rows, p.display().to_string())
        }
        None => (None, Vec::new(), String::new()),
    };
    let workspace = sfsl::tui::app::Workspace {
        cfg,
        arena_label: arena_path.display().to_string(),
        arena,
        tests,
        demos_label: ws.demos.display().to_string(),
        demos_path,
        seed: ws.seed,
    };
    let mut app = sfsl::tui::App::new(sfsl::tui::Setup {
        ws: workspace,
        method,
        writer,
        record_label: label,
        existing_rows: existing,
    });
    if learn {
        app.start_learning();
    }
    sfsl::tui::run(app).map_err(|e| Failure::Other(format!("terminal: {e}")))?;
    if let Some(p) = record {
        eprintln!("demonstrations recorded in {}", p.display());
    }
    Ok(())
}

/// The loaded inputs of an experiment.
struct Inputs {
    cfg: Arc<Config>,
    train: Arc<Arena>,
    tests: Vec<Arc<Arena>>,
    demos_path: PathBuf,
    rows: Vec<sfsl::demo::DemoRow>,
    labels: Labels,
}

impl Inputs {
    fn load(
        arena: &Path,
        test_arena: &[PathBuf],
        demos: &Path,
        common: &Common,
        supervised: bool,
    ) -> Result<Inputs, Failure> {
        let cfg = load_config(common)?;
        let train = load_arena(arena, &cfg)?;
        let test_paths = default_tests(test_arena);
        let mut tests = Vec::new();
        for p in &test_paths {
            let a = load_arena(p, &cfg)?;
            if a.routes.is_empty() {
                return Err(InputError::invalid(&a.source, "a test arena needs at least one [[route]]").into());
            }
            tests.push(a);
        }
        let demos_path = resolve(demos);
        let rows = if supervised { demo_file::read(&demos_path)? } else { Vec::new() };
        if supervised && !rows.iter().any(|r| r.mode == sfsl::control::Behaviour::Avoid) {
            return Err(InputError::invalid(&demos_path, "no demonstration pairs (avoid rows) to learn from").into());
        }
        let labels = Labels {
            train: arena.display().to_string(),
            tests: test_paths.iter().map(|p| p.display().to_string()).collect(),
            demos: demos.display().to_string(),
            demos_hash: if supervised { file_hash(&demos_path) } else { None },
        };
        Ok(Inputs { cfg, train, tests, demos_path, rows, labels })
    }

    fn experiment(&self, cfg: Config, rows: &[sfsl::demo::DemoRow]) -> Experiment {
        Experiment::new(Arc::new(cfg), self.train.clone(), self.tests.clone(), &self.demos_path, rows)
    }
}

/// A progress bar on stderr when it is a terminal, nothing otherwise.
fn progress_bar(total: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

fn batch(a: BatchArgs) -> Result<(), Failure> {
    let methods = a.exp.methods_or(&Method::DEFAULT);
    let inputs = a.exp.load(&methods)?;
    let exp = inputs.experiment((*inputs.cfg).clone(), &inputs.rows);
    let (first, runs) = match a.run_range {
        Some((s, e)) => (s, e - s),
        None => (0, a.runs),
    };
    let t = Instant::now();
    let pb = progress_bar(u64::from(runs) * methods.len() as u64, "batch");
    let result = run_batch(&exp, &methods, a.exp.seed, first, runs, a.out.is_some(), &|| pb.inc(1));
    pb.finish_and_clear();
    let elapsed = t.elapsed().as_secs_f64();
    let report = Report::new(&exp, &result, &inputs.labels);
    print!("{}", sfsl::experiment::report::table(&report));
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&report.compact_json()).map_err(|e| Failure::Other(e.to_string()))?;
        write_atomic(path, format!("{text}\n").as_bytes()).map_err(Failure::Other)?;
    }
    if let Some(dir) = &a.out {
        let tests: Vec<&Arena> = inputs.tests.iter().map(|a| a.as_ref()).collect();
        let files = write_report_dir(dir, &report, &tests).map_err(Failure::Other)?;
        eprintln!("wrote {} in {}", files.join(", "), dir.display());
    }
    eprintln!(
        "{} runs of {} methods in {:.2} s on {} threads",
        runs,
        methods.len(),
        elapsed,
        rayon::current_num_threads()
    );
    Ok(())
}

fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let mut parts = Vec::new();
    for d in dirs {
        let p = d.join("results.json");
        parts.push((p.clone(), Report::load(&p)?));
    }
    let report = Report::merge(parts)?;
    // The figures need the test arenas: load them from where the batch read them, and
    // check they are the same files.
    let cfg = Arc::new(report.config.clone());
    let mut tests = Vec::new();
    for info in &report.test_arenas {
        let a = load_arena(Path::new(&info.path), &cfg)?;
        if format!("{:016x}", a.content_hash) != info.hash {
            return Err(
                InputError::invalid(&a.source, "differs from the test arena the slices were computed with").into()
            );
        }
        tests.push(a);
    }
    print!("{}", sfsl::experiment::report::table(&report));
    let refs: Vec<&Arena> = tests.iter().map(|a| a.as_ref()).collect();
    let files = write_report_dir(out, &report, &refs).map_err(Failure::Other)?;
    eprintln!("merged {} slices ({} runs): wrote {} in {}", dirs.len(), report.runs, files.join(", "), out.display());
    Ok(())
}

fn sweep(
    inputs: Inputs,
    params: &[sfsl::experiment::sweep::Param],
    methods: &[Method],
    seed: u64,
    runs: u32,
    out: Option<&Path>,
) -> Result<(), Failure> {
    use sfsl::experiment::sweep;
    let cells: usize = params.iter().map(|p| p.values.len()).product();
    let t = Instant::now();
    let pb = progress_bar((cells * methods.len()) as u64 * u64::from(runs), "sweep");
    let spec =
        sweep::Spec { base: &inputs.cfg, params, rows: &inputs.rows, methods, seed, runs, labels: &inputs.labels };
    let grid = sweep::run(&spec, &|cfg, rows| inputs.experiment(cfg, rows), &|| pb.inc(1))
        .map_err(|e| Failure::Input(InputError::invalid(Path::new("--param"), e)))?;
    pb.finish_and_clear();
    let table = sweep::table(params, &grid, runs);
    print!("{table}");
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| Failure::Other(format!("{}: cannot create: {e}", dir.display())))?;
        let mut md = format!("# sfsl sweep\n\n{table}\n");
        if params.len() <= 2 {
            for m in sfsl::experiment::report::Metric::ALL {
                let svg = sweep::heat_map(params, &grid, m).map_err(Failure::Other)?;
                let name = format!("heat-{}.svg", m.key());
                write_atomic(&dir.join(&name), svg.as_bytes()).map_err(Failure::Other)?;
                md.push_str(&format!("![{}]({name})\n\n", m.title()));
            }
        }
        write_atomic(&dir.join("sweep.md"), md.as_bytes()).map_err(Failure::Other)?;
        let json = serde_json::to_string_pretty(&grid).map_err(|e| Failure::Other(e.to_string()))?;
        write_atomic(&dir.join("sweep.json"), format!("{json}\n").as_bytes()).map_err(Failure::Other)?;
        eprintln!("wrote sweep.md, sweep.json and heat maps in {}", dir.display());
    }
    eprintln!("{cells} cells x {} methods x {runs} runs in {:.2} s", methods.len(), t.elapsed().as_secs_f64());
    Ok(())
}
