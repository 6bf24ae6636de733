//! `sfsl sweep`: the batch over a grid of parameters. The table of the methods' means
//! and the heat maps are the report's ([`crate::report::sweep`]).
//!
//! A parameter is any key of the configuration (`fsl.temperature`, `init.pessimistic_b`,
//! ...) or one of the short names below; `demos=N` takes the first N demonstration
//! pairs (avoid rows) of each run's demonstrations (of the file with `--demos`): how
//! much supervision the learners need.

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
    let key = if name == "demos" {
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

/// The configuration with `key` set to `value` (checked like a `--config` file).
pub fn set_param(cfg: &Config, key: &str, value: &str) -> Result<Config, ValueError> {
    let mut root = toml::Value::try_from(cfg).map_err(|e| e.to_string())?;
    let (section, field) = key.split_once('.').ok_or_else(|| unknown(key))?;
    let table = root.get_mut(section).and_then(|t| t.as_table_mut()).ok_or_else(|| unknown(key))?;
    let old = table.get(field).ok_or_else(|| unknown(key))?;
    let v = match old {
        toml::Value::Integer(_) => {
            toml::Value::Integer(value.parse().map_err(|_| format!("{key}={value}: not an integer"))?)
        }
        toml::Value::Float(_) => toml::Value::Float(value.parse().map_err(|_| format!("{key}={value}: not a number"))?),
        toml::Value::Boolean(_) => {
            toml::Value::Boolean(value.parse().map_err(|_| format!("{key}={value}: not true or false"))?)
        }
        _ => toml::Value::String(value.to_string()),
    };
    table.insert(field.to_string(), v);
    let cfg: Config = root.try_into().map_err(|e: toml::de::Error| format!("{key}={value}: {}", e.message()))?;
    cfg.validate().map_err(|e| format!("{key}={value}: {e}"))?;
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
    /// Only cells A..B of the grid (0-based, end excluded, in [`SweepSpec::cells`]'
    /// order): a slice for a cluster; `sfsl merge` joins the slices.
    pub cell_range: Option<(usize, usize)>,
}

impl SweepSpec<'_> {
    /// The cells of the grid, the first parameter varying slowest.
    pub fn cells(&self) -> Vec<Vec<String>> {
        let mut grid: Vec<Vec<String>> = vec![Vec::new()];
        for p in self.params {
            grid = grid
                .into_iter()
                .flat_map(|prefix| p.values.iter().map(move |v| [prefix.clone(), vec![v.clone()]].concat()))
                .collect();
        }
        grid
    }
}

/// One cell of the grid: its values, configuration and demonstration pairs.
struct CellInputs {
    values: Vec<String>,
    cfg: Config,
    pairs: Option<usize>,
}

/// Runs the grid, handing each cell's values, experiment and batch to `cell` as it is
/// done (the report summarises them; nothing is kept here). Every cell is checked (its
/// values, and that episodes can start in the arena) before the first one runs.
pub fn run_sweep(
    spec: &SweepSpec,
    progress: &(dyn Fn() + Sync),
    cell: &mut dyn FnMut(&[String], &Experiment, &BatchResult),
) -> Result<(), InputError> {
    let param_error = |e: ValueError| e.at(Path::new("--param"));
    let mut cells = Vec::new();
    for values in spec.cells() {
        let mut cfg = spec.inputs.cfg.clone();
        let mut pairs = None;
        for (p, v) in spec.params.iter().zip(&values) {
            if p.key == "demos" {
                pairs = Some(v.parse().unwrap_or(usize::MAX));
            } else {
                cfg = set_param(&cfg, &p.key, v).map_err(param_error)?;
            }
        }
        Env::new(spec.inputs.train.clone(), &cfg).check_room().map_err(|e| {
            let named: Vec<String> = spec.params.iter().zip(&values).map(|(p, v)| format!("{}={v}", p.name)).collect();
            InputError { message: format!("with {}: {}", named.join(" "), e.message), ..e }
        })?;
        cells.push(CellInputs { values, cfg, pairs });
    }
    let (a, b) = spec.cell_range.unwrap_or((0, cells.len()));
    if b > cells.len() || a >= b {
        return Err(InputError::invalid(
            Path::new("--cell-range"),
            format!("{a}..{b} is not within the grid's {} cells", cells.len()),
        ));
    }
    for c in cells.into_iter().skip(a).take(b - a) {
        let exp = spec.inputs.experiment(c.cfg, c.pairs);
        let b = run_batch(&exp, spec.methods, spec.seed, 0, spec.runs, super::Keep::SUMMARY, progress)?;
        cell(&c.values, &exp, &b);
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
    }
}
