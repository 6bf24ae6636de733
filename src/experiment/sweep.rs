//! `sfsl sweep`: the batch over a grid of parameters. The table of the methods' means
//! and the heat maps are the report's ([`crate::report::sweep`]).
//!
//! A parameter is any key of the configuration (`fsl.temperature`, `init.pessimistic_b`,
//! ...) or one of the short names below; `demos=N` takes the first N demonstration
//! pairs (avoid rows) of each run's demonstrations (of the file with `--demos`): how
//! much supervision the learners need; `source=S1,S2,...` sets where each run's
//! demonstrations come from, a teacher (`script`, `consistent`, `careful`, `hasty`,
//! `straight`, `one-sided`: each run records its own) or a demonstration file (one
//! recording for every run), so that every method can be judged on every source.

use super::batch::{BatchResult, Experiment, run_batch};
use super::setup::Inputs;
use crate::agent::Method;
use crate::config::Config;
use crate::error::{InputError, ValueError};
use crate::task::Env;
use std::path::Path;

/// Short names of the usual parameters.
pub const ALIASES: [(&str, &str); 9] = [
    ("temperature", "fsl.temperature"),
    ("alpha0", "fsl.alpha0"),
    ("gamma", "fsl.gamma"),
    ("tau", "fsl.tau"),
    ("b", "init.pessimistic_b"),
    ("k", "init.pessimistic_k"),
    ("near_full", "fuzzy.near_full"),
    ("seek_max_turn", "control.seek_max_turn_deg"),
    ("scaled_k", "init.scaled_k"),
];

/// One swept parameter and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The name as given.
    pub name: String,
    /// The configuration key, or "demos".
    pub key: String,
    /// The values, as given.
    pub values: Vec<String>,
}

/// Parses `name=v1,v2,...`.
pub fn parse_param(s: &str) -> Result<Param, ValueError> {
    let (name, vals) = s.split_once('=').ok_or_else(|| format!("`{s}`: expected NAME=V1,V2,..."))?;
    let name = name.trim();
    let values: Vec<String> = vals.split(',').map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect();
    if values.is_empty() {
        return Err(format!("`{s}`: no values").into());
    }
    // A name or value is a cell of sweep.md's table and a word of its heading.
    if let Some(v) = std::iter::once(name)
        .chain(values.iter().map(String::as_str))
        .find(|v| v.chars().any(|c| c == '|' || c.is_control()))
    {
        return Err(
            format!("`{}`: a `|` or a control character would break sweep.md's table", crate::error::shown(v)).into()
        );
    }
    let key = if name == "source" {
        for v in &values {
            if v.parse::<crate::config::Teacher>().is_err() && !v.ends_with(".csv") {
                return Err(format!(
                    "source={v}: a teacher ({}) or a demonstration file (.csv)",
                    crate::config::Teacher::ALL.map(crate::config::Teacher::name).join(", ")
                )
                .into());
            }
        }
        "source".to_string()
    } else if name == "demos" {
        for v in &values {
            let n: usize = v.parse().map_err(|_| format!("demos={v}: not a whole number of pairs"))?;
            if n == 0 {
                return Err("demos=0: at least one pair is needed".into());
            }
        }
        "demos".to_string()
    } else {
        let key = ALIASES.iter().find(|(a, _)| *a == name).map_or(name.to_string(), |(_, k)| k.to_string());
        for v in &values {
            set_param(&Config::default(), &key, v)?;
        }
        key
    };
    Ok(Param { name: name.to_string(), key, values })
}

/// The configuration with `key` set to `value` (checked like a `--config` file): the
/// value read as the key's type (a field a written configuration leaves out at its
/// default, `robot.encoder_reading`, takes the text as it is).
pub fn set_param(cfg: &Config, key: &str, value: &str) -> Result<Config, ValueError> {
    let root = toml::Value::try_from(cfg).map_err(|e| e.to_string())?;
    let (section, field) = key.split_once('.').ok_or_else(|| unknown(key))?;
    let old = root.get(section).and_then(|t| t.get(field));
    let v = match old {
        Some(toml::Value::Integer(_)) => {
            toml::Value::Integer(value.parse().map_err(|_| format!("{key}={value}: not an integer"))?)
        }
        Some(toml::Value::Float(_)) => {
            toml::Value::Float(value.parse().map_err(|_| format!("{key}={value}: not a number"))?)
        }
        Some(toml::Value::Boolean(_)) => {
            toml::Value::Boolean(value.parse().map_err(|_| format!("{key}={value}: not true or false"))?)
        }
        _ => toml::Value::String(value.to_string()),
    };
    set_value(cfg, key, v, value)
}

/// The configuration with `key` set to the TOML value `v` (`shown` in messages), checked
/// like a `--config` file: a key the configuration does not know is refused by name.
pub fn set_value(cfg: &Config, key: &str, v: toml::Value, shown: &str) -> Result<Config, ValueError> {
    let mut root = toml::Value::try_from(cfg).map_err(|e| e.to_string())?;
    let (section, field) = key.split_once('.').ok_or_else(|| unknown(key))?;
    let table = root.get_mut(section).and_then(|t| t.as_table_mut()).ok_or_else(|| unknown(key))?;
    // A field left out of the written configuration (at its default) is inserted too: the
    // configuration's reading refuses a field it does not know.
    table.insert(field.to_string(), v);
    let cfg: Config = root.try_into().map_err(|e: toml::de::Error| {
        if e.message().starts_with("unknown field") {
            unknown(key)
        } else {
            ValueError(format!("{key}={shown}: {}", e.message()))
        }
    })?;
    cfg.validate().map_err(|e| format!("{key}={shown}: {e}"))?;
    Ok(cfg)
}

fn unknown(key: &str) -> ValueError {
    ValueError(format!(
        "unknown parameter `{key}`; use a configuration key like fsl.temperature, `demos`, or one of {}",
        ALIASES.iter().map(|(a, _)| *a).collect::<Vec<_>>().join(", ")
    ))
}

/// What a sweep runs: every cell of the grid of `params` over the experiment's inputs.
pub struct SweepSpec<'a> {
    /// The experiment's inputs.
    pub inputs: &'a Inputs,
    /// The parameters of the grid.
    pub params: &'a [Param],
    /// The methods run in every cell.
    pub methods: &'a [Method],
    /// The batch's seed in every cell.
    pub seed: u64,
    /// Runs per method and cell.
    pub runs: u32,
    /// Only cells A..B of the grid (0-based, end excluded, in [`SweepSpec::cell`]'s
    /// order): a slice for a cluster; `sfsl merge` joins the slices.
    pub cell_range: Option<(usize, usize)>,
    /// The cells given one by one (a design over a space: each cell one value of every
    /// parameter) instead of the grid of the parameters' values.
    pub design: Option<Design<'a>>,
}

/// A design's points, made as they are asked for (a slice of a large design builds only
/// its own cells).
pub struct Design<'a> {
    /// How many points the design has.
    pub points: usize,
    /// Point `i` (below `points`): one value of every parameter.
    pub point: Box<dyn Fn(usize) -> Vec<String> + Send + Sync + 'a>,
}

/// The most cells a sweep may have (a grid's product of its parameters' value counts, or
/// a design's points): a larger grid is refused before anything runs, naming its count.
pub const MAX_CELLS: usize = 1_000_000;

/// The most points a design may have (`--design`): the Sobol generator's sequence
/// length, 2^16; past it the points would repeat earlier ones.
pub const MAX_DESIGN: u32 = 1 << 16;

impl SweepSpec<'_> {
    /// How many cells the grid (or design) has, saturating at `usize::MAX`.
    pub fn cell_count(&self) -> usize {
        match &self.design {
            Some(d) => d.points,
            None => self.params.iter().fold(1usize, |n, p| n.saturating_mul(p.values.len())),
        }
    }

    /// Cell `i` of the grid, the first parameter varying slowest (made on demand: a grid
    /// is never materialised whole).
    pub fn cell(&self, i: usize) -> Vec<String> {
        if let Some(d) = &self.design {
            return (d.point)(i);
        }
        let mut rest = i;
        let mut values = vec![String::new(); self.params.len()];
        for (k, p) in self.params.iter().enumerate().rev() {
            values[k] = p.values[rest % p.values.len()].clone();
            rest /= p.values.len();
        }
        values
    }

    /// The checks made before any cell runs: no key swept twice (through a short name
    /// or not), at most [`MAX_CELLS`] cells, and `demos=N` within what a demonstration
    /// file given with `--demos` holds (without a file, each run's supervisor drives until
    /// it has N pairs, within the most rows a demonstration may have).
    pub fn check(&self) -> Result<(), InputError> {
        let param = |m: String| InputError::invalid(Path::new("--param"), m);
        for (i, p) in self.params.iter().enumerate() {
            if let Some(q) = self.params[..i].iter().find(|q| q.key == p.key) {
                let who = if q.name == p.name {
                    format!("{} is given twice", p.name)
                } else {
                    format!("{} and {} both set {}", q.name, p.name, p.key)
                };
                return Err(param(format!("{who}: sweep each key once, with all its values")));
            }
        }
        let n = self.cell_count();
        if n > MAX_CELLS {
            let count = if n == usize::MAX { "more than 2^64".to_string() } else { n.to_string() };
            return Err(param(format!("the grid has {count} cells, more than the {MAX_CELLS} a sweep may have")));
        }
        let pairs_in_file = self.inputs.demos.as_ref().map(|(path, rows)| {
            (path, rows.iter().filter(|r| r.mode == crate::control::behaviour::Behaviour::Avoid).count())
        });
        for p in self.params.iter().filter(|p| p.key == "demos") {
            for v in &p.values {
                let n: usize = v.parse().map_err(|_| param(format!("demos={v}: not a whole number of pairs")))?;
                match pairs_in_file {
                    Some((path, have)) if n > have => {
                        return Err(param(format!(
                            "demos={v}: {} has {have} pairs (avoid rows); a cell cannot take more",
                            path.display()
                        )));
                    }
                    None if n > crate::demo::MAX_DEMO_ROWS => {
                        return Err(param(format!(
                            "demos={v}: more pairs than the {} rows a demonstration may hold",
                            crate::demo::MAX_DEMO_ROWS
                        )));
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }
}

/// One cell of the grid: its values, configuration and demonstration pairs, and whether
/// its episodes can start.
struct CellInputs {
    values: Vec<String>,
    cfg: Config,
    pairs: Option<usize>,
    /// The demonstration file of a `source=FILE` cell.
    file: Option<std::sync::Arc<(std::path::PathBuf, Vec<crate::demo::DemoRow>)>>,
    runnable: bool,
}

/// What [`run_sweep`] hands over for each cell.
pub enum CellRun<'a> {
    /// The cell's experiment and batch.
    Ran(&'a Experiment, &'a BatchResult),
    /// A design's point whose episodes cannot start (no start and goal fit the arena with
    /// its clearance and distance): not run, reported as such.
    CannotStart,
}

impl SweepSpec<'_> {
    /// The cells of the slice, each checked (the sweep's checks first).
    fn prepare(&self) -> Result<Vec<CellInputs>, InputError> {
        self.check()?;
        let param_error = |e: ValueError| e.at(Path::new("--param"));
        let n = self.cell_count();
        let (a, b) = self.cell_range.unwrap_or((0, n));
        if b > n || a >= b {
            let what = if self.design.is_some() { "design's" } else { "grid's" };
            return Err(InputError::invalid(
                Path::new("--cell-range"),
                format!("{a}..{b} is not within the {what} {n} cells"),
            ));
        }
        let mut cells = Vec::new();
        let mut files = std::collections::HashMap::new();
        for values in (a..b).map(|i| self.cell(i)) {
            let mut cfg = self.inputs.cfg.clone();
            let mut pairs = None;
            let mut file = None;
            for (p, v) in self.params.iter().zip(&values) {
                if p.key == "demos" {
                    pairs = Some(v.parse().unwrap_or(usize::MAX));
                } else if p.key == "source" {
                    match v.parse::<crate::config::Teacher>() {
                        Ok(t) => cfg.supervisor.teacher = t,
                        Err(_) => {
                            if !files.contains_key(v) {
                                let path = super::setup::resolve(Path::new(v));
                                let rows = super::setup::load_demos(&path)?;
                                files.insert(v.clone(), std::sync::Arc::new((path, rows)));
                            }
                            file = files.get(v).cloned();
                        }
                    }
                } else {
                    cfg = set_param(&cfg, &p.key, v).map_err(param_error)?;
                }
            }
            let runnable = match Env::new(self.inputs.train.clone(), &cfg).check_room() {
                Ok(()) => true,
                Err(_) if self.design.is_some() => false,
                Err(e) => {
                    let named: Vec<String> =
                        self.params.iter().zip(&values).map(|(p, v)| format!("{}={v}", p.name)).collect();
                    return Err(InputError { message: format!("with {}: {}", named.join(" "), e.message), ..e });
                }
            };
            cells.push(CellInputs { values, cfg, pairs, file, runnable });
        }
        Ok(cells)
    }

    /// The cells of the slice a sweep runs and those it cannot (a design's points whose
    /// episodes cannot start), checked as [`run_sweep`] checks them.
    pub fn to_run(&self) -> Result<(usize, usize), InputError> {
        let cells = self.prepare()?;
        let runnable = cells.iter().filter(|c| c.runnable).count();
        Ok((runnable, cells.len() - runnable))
    }
}

/// Runs the grid, handing each cell's values and run to `cell` as it is done (the report
/// summarises them; nothing is kept here). Every cell is checked (its values, and that
/// episodes can start in the arena) before the first one runs: in a grid a cell that
/// cannot start an episode is an error naming it; a design's point that cannot (a space's
/// ranges allow a start-to-goal distance and clearance the arena cannot hold) is handed
/// over as [`CellRun::CannotStart`], so a slice's cells are the design's, whatever runs.
pub fn run_sweep(
    spec: &SweepSpec,
    progress: &(dyn Fn() + Sync),
    cell: &mut dyn FnMut(&[String], CellRun),
) -> Result<(), InputError> {
    for c in spec.prepare()? {
        if !c.runnable {
            cell(&c.values, CellRun::CannotStart);
            continue;
        }
        let exp = match &c.file {
            Some(f) => spec.inputs.experiment_on(c.cfg, c.pairs, &f.0, &f.1),
            None if spec.params.iter().any(|p| p.key == "source") => spec.inputs.experiment_per_run(c.cfg, c.pairs),
            None => spec.inputs.experiment(c.cfg, c.pairs),
        };
        let b = run_batch(&exp, spec.methods, spec.seed, 0, spec.runs, super::Keep::SUMMARY, progress)?;
        cell(&c.values, CellRun::Ran(&exp, &b));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_parse_and_apply() {
        let p = parse_param("temperature=0.001,0.01").unwrap();
        assert_eq!(p.key, "fsl.temperature");
        assert_eq!(p.values, vec!["0.001", "0.01"]);
        let c = set_param(&Config::default(), "fsl.temperature", "0.01").unwrap();
        assert_eq!(c.fsl.temperature, 0.01);
        let c = set_param(&Config::default(), "protocol.max_episodes", "20").unwrap();
        assert_eq!(c.protocol.max_episodes, 20);
        assert!(parse_param("lambda=1").unwrap_err().0.contains("unknown parameter"));
        assert!(parse_param("temperature=-1").unwrap_err().0.contains("fsl.temperature must be within [1e-12, 1e6]"));
        assert!(parse_param("temperature").is_err());
        assert!(parse_param("demos=0").is_err());
        assert_eq!(parse_param("demos=10,20").unwrap().key, "demos");
        // A key a written configuration leaves out at its default is still a key (it was
        // refused as unknown while the defaults' file had no line for it).
        let c = set_param(&Config::default(), "robot.encoder_reading", "signed").unwrap();
        assert_eq!(c.robot.encoder_reading, crate::config::EncoderReading::Signed);
        let e = set_param(&Config::default(), "robot.encoder_reading", "sideways").unwrap_err().0;
        assert!(e.starts_with("robot.encoder_reading=sideways: unknown variant"), "{e}");
        assert!(
            set_param(&Config::default(), "robot.wheels", "3")
                .unwrap_err()
                .0
                .contains("unknown parameter `robot.wheels`")
        );
    }

    #[test]
    fn a_grid_cell_is_made_on_demand_in_the_grid_order() {
        let inputs = crate::experiment::Inputs::load(
            &crate::experiment::Sources {
                train: "arenas/training.toml".into(),
                tests: vec![],
                demos: None,
                config: None,
                no_noise: false,
            },
            false,
        )
        .unwrap();
        let params = [parse_param("temperature=1,2").unwrap(), parse_param("alpha0=0.1,0.2,0.3").unwrap()];
        let spec = SweepSpec {
            inputs: &inputs,
            params: &params,
            methods: &[],
            seed: 1,
            runs: 1,
            cell_range: None,
            design: None,
        };
        assert_eq!(spec.cell_count(), 6);
        let cells: Vec<Vec<String>> = (0..6).map(|i| spec.cell(i)).collect();
        let want: Vec<Vec<String>> = ["1", "2"]
            .iter()
            .flat_map(|t| ["0.1", "0.2", "0.3"].iter().map(move |a| vec![t.to_string(), a.to_string()]))
            .collect();
        assert_eq!(cells, want, "the first parameter varies slowest");
        // A huge grid is counted, never built.
        let big: Vec<Param> = (0..5)
            .map(|_| {
                parse_param(&format!("tau={}", (1..=81).map(|i| i.to_string()).collect::<Vec<_>>().join(","))).unwrap()
            })
            .collect();
        let spec = SweepSpec { params: &big, ..spec };
        assert_eq!(spec.cell_count(), 81usize.pow(5));
        assert_eq!(spec.cell(81usize.pow(5) - 1), vec!["81"; 5]);
    }
}
