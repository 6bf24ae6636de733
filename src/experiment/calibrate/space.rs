//! The search space of `sfsl calibrate` (`configs/calibration-space.toml`): the open
//! choices of the model, each a configuration key with its range and scale, the paper's
//! row to match and the objective's weights.
//!
//! ```toml
//! [target]                 # the paper's FSL row (Table 1)
//! ldi = 37.6
//! failure_rate_1 = 87.3
//! failure_rate_2 = 2.0
//! distance_cm = 124.0
//! [weights]                # of |ln((sim + c) / (paper + c))|, c = 1 for the counts
//! ldi = 1.0
//! failure_rate_1 = 1.0
//! failure_rate_2 = 0.25
//! distance_cm = 0.25
//! [routes]                 # the paper's "the robot could reach the goal" as a penalty
//! min_reached = 0.95       # share of the test routes reached, on average
//! penalty = 20.0           # J += penalty x the shortfall below it
//! paper_routes = 2         # Failure Rate 2 compared on the paper's two test routes
//! [fixed]                  # keys set for every evaluation (not searched)
//! "robot.encoder_reading" = "signed"
//! [[param]]
//! key = "fsl.temperature"  # a numeric key of the configuration
//! min = 1e-5
//! max = 1e-1
//! scale = "log"            # or "linear"
//! ```
//!
//! Every check names the file, line and column: an unknown field, a key that is not a
//! numeric key of the configuration or is listed twice, a range that is empty, outside
//! the key's valid range, or not positive on a log scale, a weight outside [0, 1000] or a
//! target outside [1e-3, 1e9] (Failure Rate 2's from 0), so that the objective is finite,
//! a routes share outside [0, 1] or penalty outside [0, 1000], a fixed key that is not a
//! key of the configuration, takes a value it refuses, or is also searched.

use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

use super::super::sweep::{MAX_DESIGN, set_param, set_value};
use super::objective::{Goal, RouteGoal};
use crate::config::Config;
use crate::error::InputError;
use crate::experiment::paper::{PAPER_FSL, Row};
use crate::files::read_text_limited;

/// How a key's range is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Evenly in the value.
    Linear,
    /// Evenly in the logarithm of the value (for rates and temperatures).
    Log,
}

/// One searched key.
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct SpaceParam {
    /// The configuration key (`fsl.temperature`).
    pub key: String,
    /// The least value searched.
    pub min: f64,
    /// The largest value searched.
    pub max: f64,
    /// How the range is searched.
    pub scale: Scale,
}

impl SpaceParam {
    /// The value at `u` in [0, 1] of the range (clamped into it).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp(),
        }
    }

    /// Where `v` lies in the range, in [0, 1] (clamped).
    pub fn unit(&self, v: f64) -> f64 {
        let u = match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log => (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln()),
        };
        if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.5 }
    }
}

/// The largest weight a space may give a figure: with the targets' bounds J stays below
/// 4 x 1000 x ln(1e12), far under [`super::FAILED`], the mark of an evaluation that failed.
pub const MAX_WEIGHT: f64 = 1e3;
/// The smallest target of LDI, Failure Rate 1 and distance (Failure Rate 2's may be 0).
pub const MIN_TARGET: f64 = 1e-3;
/// The largest target of any figure.
pub const MAX_TARGET: f64 = 1e9;

/// The default weights of the objective: LDI and Failure Rate 1 first, the test's two
/// figures a quarter.
pub const DEFAULT_WEIGHTS: Row = Row { ldi: 1.0, failure_rate_1: 1.0, failure_rate_2: 0.25, distance_cm: 0.25 };

fn row_values(r: &Row) -> [(&'static str, f64); 4] {
    [
        ("ldi", r.ldi),
        ("failure_rate_1", r.failure_rate_1),
        ("failure_rate_2", r.failure_rate_2),
        ("distance_cm", r.distance_cm),
    ]
}

/// A parsed and checked space file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct Space {
    /// The row the search brings FSL to.
    pub target: Row,
    /// The objective's weight of each figure.
    pub weights: Row,
    /// The routes' constraint (none without `[routes]`).
    #[serde(default = "no_routes")]
    pub routes: RouteGoal,
    /// Keys set for every evaluation, by name (`robot.encoder_reading`).
    #[serde(default)]
    pub fixed: std::collections::BTreeMap<String, toml::Value>,
    /// The keys searched, in the file's order.
    pub params: Vec<SpaceParam>,
    /// FNV-1a of what the file says (the target, weights and keys, not its comments or
    /// layout): a resumed search checks it.
    pub hash: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpaceFile {
    target: Option<Spanned<Row>>,
    weights: Option<Spanned<Row>>,
    routes: Option<Spanned<RouteGoal>>,
    fixed: Option<Spanned<toml::Table>>,
    #[serde(default)]
    param: Vec<ParamFile>,
}

fn no_routes() -> RouteGoal {
    RouteGoal::NONE
}

/// `base` with `fixed`'s keys set, each as [`set_value`] sets it.
pub fn apply_fixed(base: &Config, fixed: &std::collections::BTreeMap<String, toml::Value>) -> Result<Config, String> {
    fixed
        .iter()
        .try_fold(base.clone(), |cfg, (key, v)| set_value(&cfg, key, v.clone(), &v.to_string()).map_err(|e| e.0))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamFile {
    key: Spanned<String>,
    min: Spanned<f64>,
    max: Spanned<f64>,
    scale: Scale,
}

/// Most keys a space may search.
pub const MAX_PARAMS: usize = 64;

impl Space {
    /// Whether the target is the paper's FSL row (the default) to its printed precision
    /// (the shipped space writes its 124.001 cm as 124.0): what the reports call it.
    pub fn targets_the_paper(&self) -> bool {
        let (t, p) = (row_values(&self.target), row_values(&PAPER_FSL));
        t.iter().zip(&p).all(|((_, a), (_, b))| (a - b).abs() < 0.01)
    }

    /// Reads and checks a space file.
    pub fn load(path: &Path) -> Result<Space, InputError> {
        let text = read_text_limited(path)?;
        Space::parse(path, &text)
    }

    /// Parses and checks space text; `path` names it in messages.
    pub fn parse(path: &Path, text: &str) -> Result<Space, InputError> {
        let f: SpaceFile = toml::from_str(text).map_err(|e| InputError::toml(path, text, &e))?;
        let at = |offset: usize, m: String| InputError::at_offset(path, text, offset, m);
        let mut rows = [PAPER_FSL, DEFAULT_WEIGHTS];
        for (k, (given, what)) in [(&f.target, "target"), (&f.weights, "weights")].into_iter().enumerate() {
            if let Some(r) = given {
                for (name, v) in row_values(r.get_ref()) {
                    // Bounded so that every term of J, and J, stays finite: a target of
                    // 1e-320 or a weight of 1e308 made J infinite.
                    let (lo, hi) = match (what, name) {
                        ("weights", _) => (0.0, MAX_WEIGHT),
                        (_, "failure_rate_2") => (0.0, MAX_TARGET),
                        _ => (MIN_TARGET, MAX_TARGET),
                    };
                    if !(v.is_finite() && (lo..=hi).contains(&v)) {
                        return Err(at(
                            r.span().start,
                            format!("{what}.{name} must be within [{lo}, {hi}], got {v:?}"),
                        ));
                    }
                }
                rows[k] = *r.get_ref();
            }
        }
        if row_values(&rows[1]).iter().all(|(_, w)| *w == 0.0) {
            return Err(InputError::invalid(path, "weights: at least one weight must be above 0"));
        }
        let routes = match &f.routes {
            Some(r) => {
                let g = *r.get_ref();
                if !((0.0..=1.0).contains(&g.min_reached)
                    && (0.0..=MAX_WEIGHT).contains(&g.penalty)
                    && (0.0..=1000.0).contains(&g.paper_routes))
                {
                    return Err(at(
                        r.span().start,
                        format!(
                            "routes: min_reached must be within [0, 1], penalty within [0, {MAX_WEIGHT}] and paper_routes within [0, 1000], got {:?}, {:?} and {:?}",
                            g.min_reached, g.penalty, g.paper_routes
                        ),
                    ));
                }
                g
            }
            None => RouteGoal::NONE,
        };
        let fixed: std::collections::BTreeMap<String, toml::Value> = f
            .fixed
            .as_ref()
            .map(|t| t.get_ref().iter().map(|(k, v)| (k.trim().to_string(), v.clone())).collect())
            .unwrap_or_default();
        if let Some(t) = &f.fixed {
            for (key, v) in &fixed {
                set_value(&Config::default(), key, v.clone(), &v.to_string())
                    .map_err(|e| at(t.span().start, format!("fixed.{key}: {e}")))?;
            }
        }
        if f.param.is_empty() {
            return Err(InputError::invalid(path, "the space has no [[param]] to search"));
        }
        if f.param.len() > MAX_PARAMS {
            return Err(InputError::invalid(path, format!("at most {MAX_PARAMS} [[param]], found {}", f.param.len())));
        }
        let numeric = numeric_keys();
        let mut params: Vec<SpaceParam> = Vec::new();
        for p in &f.param {
            let key = p.key.get_ref().trim().to_string();
            let key_at = p.key.span().start;
            if whole_number_keys().contains(&key) {
                return Err(at(
                    key_at,
                    format!(
                        "`{key}` takes whole numbers: a space searches keys with fractional values only (sweep it with `sfsl sweep --param {key}=...`)"
                    ),
                ));
            }
            if !numeric.contains(&key) {
                return Err(at(
                    key_at,
                    format!("`{key}` is not a numeric key of the configuration (see docs/configuration.md)"),
                ));
            }
            if params.iter().any(|q| q.key == key) {
                return Err(at(key_at, format!("`{key}` is listed twice")));
            }
            if fixed.contains_key(&key) {
                return Err(at(key_at, format!("`{key}` is both searched and in [fixed]")));
            }
            let (min, max) = (*p.min.get_ref(), *p.max.get_ref());
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(at(p.min.span().start, format!("{key}: the range [{min}, {max}] is empty or not finite")));
            }
            if p.scale == Scale::Log && min <= 0.0 {
                return Err(at(p.min.span().start, format!("{key}: a log scale needs min above 0, got {min}")));
            }
            for (v, span) in [(min, p.min.span()), (max, p.max.span())] {
                set_param(&Config::default(), &key, &format!("{v:?}"))
                    .map_err(|e| at(span.start, format!("{key} = {v}: {e}")))?;
            }
            params.push(SpaceParam { key, min, max, scale: p.scale });
        }
        // A space without [routes] and [fixed] hashes as it did before they existed.
        let canonical = if routes == RouteGoal::NONE && fixed.is_empty() {
            serde_json::to_string(&(rows[0], rows[1], &params))
        } else {
            serde_json::to_string(&(rows[0], rows[1], &params, routes, &fixed))
        }
        .unwrap_or_default();
        let hash = crate::files::fnv1a(canonical.as_bytes());
        Ok(Space { target: rows[0], weights: rows[1], routes, fixed, params, hash })
    }

    /// What the objective measures against.
    pub fn goal(&self) -> Goal<'_> {
        Goal { target: &self.target, weights: &self.weights, routes: &self.routes }
    }

    /// `base` with the fixed keys set and every searched key at the value of `u` (one
    /// coordinate per key, in [0, 1]).
    pub fn config(&self, base: &Config, u: &[f64]) -> Result<Config, InputError> {
        let mut cfg = apply_fixed(base, &self.fixed).map_err(|e| InputError::invalid(Path::new("--space"), e))?;
        for (p, &x) in self.params.iter().zip(u) {
            cfg = set_param(&cfg, &p.key, &format!("{:?}", p.value(x))).map_err(|e| e.at(Path::new("--space")))?;
        }
        Ok(cfg)
    }

    /// Point `i` of an Owen-scrambled Sobol sequence over the space (the `sobol_burley`
    /// crate, scrambled by `seed`): each key's value, in the space's order. Points are
    /// made one by one, so a slice of a large design costs only its own points.
    pub fn sobol_point(&self, i: u32, seed: u64) -> Vec<f64> {
        let scramble = (crate::seeds::mix(seed) >> 32) as u32;
        self.params
            .iter()
            .enumerate()
            .map(|(d, p)| p.value(f64::from(sobol_burley::sample(i, d as u32, scramble))))
            .collect()
    }

    /// The first `n` points of [`Space::sobol_point`] (`n` at most [`MAX_DESIGN`]). A
    /// low-discrepancy design covers the cube more evenly than as many random points
    /// (`sfsl sweep --space FILE --design N`).
    pub fn sobol(&self, n: u32, seed: u64) -> Vec<Vec<f64>> {
        (0..n.min(MAX_DESIGN)).map(|i| self.sobol_point(i, seed)).collect()
    }

    /// The significant digits each key's values are written with in a design of `n`
    /// points: four, or as many as `n` points spread over the key's range need to stay
    /// apart (a narrow range once collapsed a design to one point), at most nine (the
    /// generator's coordinates are single precision).
    pub fn design_digits(&self, n: u32) -> Vec<usize> {
        let n = f64::from(n.max(1));
        self.params
            .iter()
            .map(|p| {
                // The ratio of a value to the spacing of n points around it.
                let ratio = match p.scale {
                    Scale::Linear => p.min.abs().max(p.max.abs()) * n / (p.max - p.min),
                    Scale::Log => n / (p.max / p.min).ln(),
                };
                let need = ratio.log10().ceil() + 1.0;
                if need.is_finite() { (need as usize).clamp(4, 9) } else { 4 }
            })
            .collect()
    }

    /// Point `i` of a design of `n` points, written as a sweep's cell (each key with
    /// [`Space::design_digits`]).
    pub fn design_point(&self, n: u32, seed: u64, i: u32) -> Vec<String> {
        let digits = self.design_digits(n);
        self.sobol_point(i, seed).into_iter().zip(digits).map(|(v, d)| significant(v, d)).collect()
    }

    /// [`Space::design_point`] for every point of a design of `n`.
    pub fn design(&self, n: u32, seed: u64) -> Vec<Vec<String>> {
        (0..n.min(MAX_DESIGN)).map(|i| self.design_point(n, seed, i)).collect()
    }

    /// A sweep over `n` points of [`Space::design`]: one parameter per key (its values
    /// are the design's cells, given one by one) and the design, whose points are made
    /// as the sweep asks for them.
    pub fn design_params(
        &self,
        n: u32,
        seed: u64,
    ) -> (Vec<crate::experiment::Param>, crate::experiment::Design<'static>) {
        let params = self
            .params
            .iter()
            .map(|p| crate::experiment::Param { name: p.key.clone(), key: p.key.clone(), values: Vec::new() })
            .collect();
        let n = n.min(MAX_DESIGN);
        let design = crate::experiment::Design {
            points: n as usize,
            point: Box::new({
                let space = self.clone();
                move |i| space.design_point(n, seed, i as u32)
            }),
        };
        (params, design)
    }

    /// Where `cfg`'s values lie in the space, each checked to lie within its key's range:
    /// a base point outside would be moved into the space and reported as `cfg`'s
    /// (`sfsl sensitivity` once did, with a blank base value). `what` names the
    /// configuration (`--config`, or the defaults).
    pub fn base_unit(&self, cfg: &Config, what: &str) -> Result<Vec<f64>, InputError> {
        let table = toml::Value::try_from(cfg).map_err(|e| InputError::invalid(Path::new(what), e.to_string()))?;
        for p in &self.params {
            let Some(v) = value_at(&table, &p.key) else { continue };
            if !(p.min..=p.max).contains(&v) {
                return Err(InputError::invalid(
                    Path::new(what),
                    format!(
                        "the base configuration's {} = {v:?} lies outside the space's range {}..{}: widen the space or start inside it",
                        p.key,
                        four_digits(p.min),
                        four_digits(p.max)
                    ),
                ));
            }
        }
        Ok(self.unit_of(cfg))
    }

    /// Where `cfg`'s values lie in the space (clamped into it).
    pub fn unit_of(&self, cfg: &Config) -> Vec<f64> {
        let table = toml::Value::try_from(cfg).ok();
        self.params
            .iter()
            .map(|p| {
                let v = table.as_ref().and_then(|t| value_at(t, &p.key)).unwrap_or((p.min + p.max) / 2.0);
                p.unit(v)
            })
            .collect()
    }
}

/// A key's value to four significant digits (trailing zeros dropped), in exponent form
/// when tiny or huge.
pub(crate) fn four_digits(v: f64) -> String {
    significant(v, 4)
}

pub(crate) use crate::stats::significant;

fn value_at(t: &toml::Value, key: &str) -> Option<f64> {
    let (section, field) = key.split_once('.')?;
    let v = t.get(section)?.get(field)?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The configuration's float keys, `section.name` (a space searches no integer or
/// boolean key).
fn numeric_keys() -> Vec<String> {
    keys_where(toml::Value::is_float)
}

/// The configuration's integer keys (a space refuses them by name).
fn whole_number_keys() -> Vec<String> {
    keys_where(toml::Value::is_integer)
}

fn keys_where(kind: fn(&toml::Value) -> bool) -> Vec<String> {
    let mut keys = Vec::new();
    if let Ok(toml::Value::Table(t)) = toml::Value::try_from(Config::default()) {
        for (section, v) in t {
            if let toml::Value::Table(inner) = v {
                for (k, x) in inner {
                    if kind(&x) {
                        keys.push(format!("{section}.{k}"));
                    }
                }
            }
        }
    }
    keys
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Space, InputError> {
        Space::parse(Path::new("s.toml"), text)
    }

    const GOOD: &str = "[[param]]\nkey = \"fsl.temperature\"\nmin = 1e-5\nmax = 0.1\nscale = \"log\"\n\n[[param]]\nkey = \"robot.step_cm\"\nmin = 0.5\nmax = 2.5\nscale = \"linear\"\n";

    #[test]
    fn a_space_maps_the_unit_cube_onto_its_ranges() {
        let s = parse(GOOD).unwrap();
        assert_eq!((s.target, s.weights), (PAPER_FSL, DEFAULT_WEIGHTS));
        let t = &s.params[0];
        assert!((t.value(0.0) - 1e-5).abs() < 1e-18 && (t.value(1.0) - 0.1).abs() < 1e-15);
        assert!((t.value(0.5) - 1e-3).abs() < 1e-15, "the middle of a log range is the geometric mean");
        assert_eq!(s.params[1].value(0.25), 1.0);
        let cfg = s.config(&Config::default(), &[0.5, 0.25]).unwrap();
        assert!((cfg.fsl.temperature - 1e-3).abs() < 1e-15);
        assert_eq!(cfg.robot.step_cm, 1.0);
        let back = s.unit_of(&cfg);
        assert!((back[0] - 0.5).abs() < 1e-12 && (back[1] - 0.25).abs() < 1e-12, "{back:?}");
        // Outside the cube is clamped into it.
        assert_eq!(s.params[1].value(1.7), 2.5);
        // The hash a resumed search checks is of the content, not the comments.
        assert_eq!(parse(&format!("# a note\n{GOOD}")).unwrap().hash, s.hash);
        assert_ne!(parse(&GOOD.replace("max = 2.5", "max = 2.4")).unwrap().hash, s.hash);
    }

    #[test]
    fn a_sobol_design_fills_the_space_evenly_and_is_seeded() {
        let s = parse(GOOD).unwrap();
        let d = s.sobol(64, 7);
        assert_eq!(d, s.sobol(64, 7));
        assert_ne!(d, s.sobol(64, 8), "the seed scrambles the design");
        // Each key's values in its range, and each quarter of the step's (linear) range
        // holds exactly a quarter of the 64 points: a Sobol net's stratification.
        for p in &d {
            assert!((1e-5..=0.1).contains(&p[0]) && (0.5..=2.5).contains(&p[1]), "{p:?}");
        }
        for q in 0..4 {
            let lo = 0.5 + 0.5 * f64::from(q);
            assert_eq!(d.iter().filter(|p| p[1] >= lo && p[1] < lo + 0.5).count(), 16, "quarter {q}");
        }
        assert_eq!(four_digits(3.0604e-5), "3.060e-5");
        assert_eq!(four_digits(0.963_04), "0.963");
        assert_eq!(four_digits(27632.4), "27632");
        assert_eq!(s.design(2, 7)[0][1], four_digits(d[0][1]));
    }

    /// A narrow range keeps its points apart (four digits once wrote sixteen points of a
    /// range 1e-6 wide as one value), and a point made alone is the design's.
    #[test]
    fn a_design_of_a_narrow_space_keeps_its_points_apart() {
        let narrow = GOOD
            .replace("max = 2.5", "max = 0.50001")
            .replace("min = 1e-5\nmax = 0.1", "min = 3.1e-4\nmax = 3.1001e-4");
        let s = parse(&narrow).unwrap();
        let d = s.design(16, 3);
        for k in 0..2 {
            let mut values: Vec<&String> = d.iter().map(|c| &c[k]).collect();
            values.sort();
            values.dedup();
            assert_eq!(values.len(), 16, "key {k}: {d:?}");
        }
        assert_eq!(s.design_point(16, 3, 11), d[11]);
        assert_eq!(s.design_digits(16).len(), 2);
        assert!(parse(GOOD).unwrap().design_digits(16).iter().all(|&n| n == 4), "a wide range keeps four digits");
        assert_eq!(significant(0.123_456_78, 6), "0.123457");
        assert_eq!(significant(3.1000012e-4, 8), "3.1000012e-4");
    }

    #[test]
    fn bad_spaces_name_the_line_and_column() {
        for (text, line, col, what) in [
            ("[[param]]\nkey = \"fsl.warmth\"\nmin = 1\nmax = 2\nscale = \"log\"\n", 2, 7, "not a numeric key"),
            (
                "[[param]]\nkey = \"protocol.max_steps\"\nmin = 100\nmax = 500\nscale = \"linear\"\n",
                2,
                7,
                "`protocol.max_steps` takes whole numbers: a space searches keys with fractional values only",
            ),
            ("[[param]]\nkey = \"fsl.gamma\"\nmin = 0.9\nmax = 0.5\nscale = \"linear\"\n", 3, 7, "empty"),
            ("[[param]]\nkey = \"fsl.gamma\"\nmin = 0.0\nmax = 0.5\nscale = \"log\"\n", 3, 7, "log scale"),
            (
                "[[param]]\nkey = \"fsl.gamma\"\nmin = 0.5\nmax = 1.5\nscale = \"linear\"\n",
                4,
                7,
                "fsl.gamma must be within",
            ),
            (
                "[[param]]\nkey = \"fsl.gamma\"\nmin = 0.5\nmax = 0.9\nscale = \"linear\"\ncolour = 3\n",
                6,
                1,
                "unknown field",
            ),
            ("[[param]]\nkey = \"fsl.gamma\"\nmin = 0.5\nmax = 0.9\nscale = \"cubic\"\n", 5, 9, "unknown variant"),
            (
                &format!("{GOOD}[[param]]\nkey = \"robot.step_cm\"\nmin = 1\nmax = 2\nscale = \"linear\"\n"),
                13,
                7,
                "twice",
            ),
            (
                &format!("[target]\nldi = -3\nfailure_rate_1 = 1\nfailure_rate_2 = 1\ndistance_cm = 1\n{GOOD}"),
                1,
                1,
                "target.ldi",
            ),
            // What once made J infinite, and drawing its convergence hang.
            (
                &format!("[weights]\nldi = 1e308\nfailure_rate_1 = 1\nfailure_rate_2 = 1\ndistance_cm = 1\n{GOOD}"),
                1,
                1,
                "weights.ldi must be within [0, 1000], got 1e308",
            ),
            (
                &format!("[target]\nldi = 1e-320\nfailure_rate_1 = 1\nfailure_rate_2 = 1\ndistance_cm = 1\n{GOOD}"),
                1,
                1,
                "target.ldi must be within [0.001, 1000000000]",
            ),
            (
                &format!("[routes]\nmin_reached = 1.5\npenalty = 20\n{GOOD}"),
                1,
                1,
                "routes: min_reached must be within [0, 1]",
            ),
            (&format!("[routes]\nmin_reached = 0.9\npenalty = 20\nslack = 1\n{GOOD}"), 4, 1, "unknown field"),
            (
                &format!("[fixed]\n\"robot.encoder_reading\" = \"sideways\"\n{GOOD}"),
                1,
                1,
                "fixed.robot.encoder_reading",
            ),
            (&format!("[fixed]\n\"robot.wheels\" = 3\n{GOOD}"), 1, 1, "fixed.robot.wheels"),
            (&format!("[fixed]\n\"robot.step_cm\" = 0.8\n{GOOD}"), 10, 7, "both searched and in [fixed]"),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!((e.line, e.column), (Some(line), Some(col)), "{what}: {e}");
            assert!(e.message.contains(what), "{what}: {e}");
        }
        assert!(parse("").unwrap_err().message.contains("no [[param]]"));
        let zero = format!("[weights]\nldi = 0\nfailure_rate_1 = 0\nfailure_rate_2 = 0\ndistance_cm = 0\n{GOOD}");
        assert!(parse(&zero).unwrap_err().message.contains("at least one weight"));
    }

    #[test]
    fn fixed_keys_are_set_at_every_point_and_routes_enter_the_hash() {
        let text = format!(
            "[routes]\nmin_reached = 0.95\npenalty = 20\npaper_routes = 2\n[fixed]\n\"robot.encoder_reading\" = \"signed\"\n{GOOD}"
        );
        let s = parse(&text).unwrap();
        assert_eq!(s.routes, RouteGoal { min_reached: 0.95, penalty: 20.0, paper_routes: 2.0 });
        let cfg = s.config(&Config::default(), &[0.5, 0.0]).unwrap();
        assert_eq!(cfg.robot.encoder_reading, crate::config::EncoderReading::Signed);
        assert_eq!(cfg.robot.step_cm, 0.5);
        // A space without them hashes as before; with them, otherwise.
        assert_ne!(s.hash, parse(GOOD).unwrap().hash);
        assert_eq!(parse(GOOD).unwrap().routes, RouteGoal::NONE);
    }
}
