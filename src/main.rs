//! The `sfsl` command line: the workbench (default), `--batch`, and the subcommands.

use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use sfsl::config::Config;
use sfsl::demo::{file as demo_file, write_demo};
use sfsl::error::InputError;
use sfsl::experiment::{Experiment, Method, methods, report, run_batch};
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
    /// Training arena.
    #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
    arena: PathBuf,
    /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
    #[arg(long = "test-arena", value_name = "PATH")]
    test_arena: Vec<PathBuf>,
    /// Demonstration file.
    #[arg(long, value_name = "PATH", default_value = "demos/training.csv")]
    demos: PathBuf,
    /// Independent runs per method.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    runs: u32,
    /// Seed of the first run (run i uses seed + i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Comma-separated methods (sfsl, fsl, lse, sfsl-p, sfsl-scaled, fsl-p, sfsl-p-shuffled, fql, sfql, init).
    #[arg(long, value_name = "LIST", default_value = "sfsl,fsl,lse,sfsl-p", value_parser = parse_methods)]
    methods: MethodList,
    /// Write the results as JSON.
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

/// A comma-separated list of methods, as one flag value.
#[derive(Debug, Clone)]
struct MethodList(Vec<Method>);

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

/// Writes a file under a temporary name and renames it into place.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let fail = |e: std::io::Error| Failure::Other(format!("{}: cannot write: {e}", path.display()));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e)
    })
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.cmd {
        Some(Cmd::Demo { arena, samples, seed, out, common }) => {
            let cfg = load_config(&common)?;
            let arena = load_arena(&arena, &cfg)?;
            let t = Instant::now();
            let s = write_demo(arena, cfg, samples as usize, seed, &out)?;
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
        None if cli.batch.batch => batch(cli.batch),
        None => {
            let b = cli.batch;
            let ws = Workbench { demos: b.demos, seed: b.seed, test_arena: b.test_arena, common: b.common };
            workbench(&b.arena, &ws, Some(new_recording_path()), Method::Sfsl, false)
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
    let mut app = sfsl::tui::App::new(sfsl::tui::Setup {
        cfg,
        arena_label: arena_path.display().to_string(),
        arena,
        tests,
        demos_label: ws.demos.display().to_string(),
        demos_path,
        seed: ws.seed,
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

fn batch(a: BatchArgs) -> Result<(), Failure> {
    let cfg = load_config(&a.common)?;
    let train = load_arena(&a.arena, &cfg)?;
    let test_paths = default_tests(&a.test_arena);
    let mut tests = Vec::new();
    for p in &test_paths {
        let arena = load_arena(p, &cfg)?;
        if arena.routes.is_empty() {
            return Err(InputError::invalid(&arena.source, "a test arena needs at least one [[route]]").into());
        }
        tests.push(arena);
    }
    let methods = a.methods.0.clone();
    let demos_path = resolve(&a.demos);
    let rows = if methods.iter().any(|m| m.supervised()) { demo_file::read(&demos_path)? } else { Vec::new() };
    let exp = Experiment::new(cfg, train, tests, &demos_path, &rows);
    if methods.iter().any(|m| m.supervised()) && exp.pairs.is_empty() {
        return Err(
            InputError::invalid(&demos_path, "no demonstration rows to learn from (the avoid rows are used)").into()
        );
    }
    let t = Instant::now();
    let result = run_batch(&exp, &methods, a.seed, 0, a.runs, false, &|| {});
    let elapsed = t.elapsed().as_secs_f64();
    print!("{}", report::table(&exp, &result));
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&report::json(&result)).map_err(|e| Failure::Other(e.to_string()))?;
        write_atomic(path, format!("{text}\n").as_bytes())?;
    }
    eprintln!(
        "{} runs of {} methods in {:.2} s on {} threads",
        a.runs,
        methods.len(),
        elapsed,
        rayon::current_num_threads()
    );
    Ok(())
}
