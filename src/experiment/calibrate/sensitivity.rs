//! `sfsl sensitivity`: each open choice moved on its own, a step below and above a base
//! point (a tenth of its searched range, in the space's scale), with SFSL and FSL run on
//! the same seeds at every point: how each choice moves FSL's LDI and Failure Rate 1,
//! and SFSL's gain over FSL (the ratios of their mean LDIs and of their mean Failures
//! Rates 1), each with a 95% interval (a t interval for FSL's means; for the ratios a
//! percentile bootstrap over the runs, resampling seeds so that SFSL's and FSL's run of
//! a seed stay together).

use crate::stats::{mean, summarize};
use rand::Rng;

use super::space::Space;
use crate::agent::Method;
use crate::config::Config;
use crate::error::InputError;
use crate::experiment::batch::{Keep, RunSummary, run_batch};
use crate::experiment::setup::Inputs;
use crate::seeds::{rng_for, stream};

/// A figure with its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The estimate.
    pub value: f64,
    /// The interval's lower end.
    pub lo: f64,
    /// The interval's upper end.
    pub hi: f64,
}

/// SFSL and FSL at one point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointResult {
    /// FSL's mean LDI.
    pub fsl_ldi: Estimate,
    /// FSL's mean Failure Rate 1.
    pub fsl_fr1: Estimate,
    /// SFSL's mean LDI over FSL's.
    pub ldi_ratio: Estimate,
    /// SFSL's mean Failure Rate 1 over FSL's.
    pub fr1_ratio: Estimate,
}

/// One key moved below and above the base.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct KeyEffect {
    /// The key.
    pub key: String,
    /// Its value at the base point.
    pub base: f64,
    /// Its value a step below (None at the range's lower edge).
    pub low: Option<(f64, PointResult)>,
    /// Its value a step above (None at the range's upper edge).
    pub high: Option<(f64, PointResult)>,
}

/// A sensitivity analysis around one base point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sensitivity {
    /// Runs per method and point.
    pub runs: u32,
    /// The first run seed.
    pub seed: u64,
    /// The step, as a share of each key's searched range (in its scale).
    pub step: f64,
    /// SFSL and FSL at the base point.
    pub base: PointResult,
    /// Every key of the space.
    pub keys: Vec<KeyEffect>,
}

/// The mean of `v` with its 95% t interval.
fn t_interval(v: &[f64]) -> Estimate {
    let s = summarize(v);
    Estimate { value: s.mean, lo: s.mean - s.ci95, hi: s.mean + s.ci95 }
}

/// The ratio of the means of `a` over `b` (paired by index) with a percentile bootstrap.
fn ratio(a: &[f64], b: &[f64], rng: &mut crate::seeds::SimRng) -> Estimate {
    let value = mean(a) / mean(b);
    let n = a.len();
    let mut rs: Vec<f64> = (0..2000)
        .map(|_| {
            let (mut sa, mut sb) = (0.0, 0.0);
            for _ in 0..n {
                let i = rng.random_range(0..n);
                sa += a[i];
                sb += b[i];
            }
            sa / sb
        })
        .filter(|r| r.is_finite())
        .collect();
    rs.sort_by(f64::total_cmp);
    if rs.is_empty() {
        return Estimate { value, lo: f64::NAN, hi: f64::NAN };
    }
    let at = |q: f64| rs[((q * rs.len() as f64) as usize).min(rs.len() - 1)];
    Estimate { value, lo: at(0.025), hi: at(0.975) }
}

fn point(inputs: &Inputs, cfg: Config, runs: u32, seed: u64, tag: u64) -> Result<PointResult, InputError> {
    let exp = inputs.experiment(cfg, None);
    let b = run_batch(&exp, &[Method::SFSL, Method::FSL], seed, 0, runs, Keep::SUMMARY, &|| {})?;
    let of = |m: usize, f: fn(&RunSummary) -> Option<u32>| -> Vec<f64> {
        b.methods[m].runs.iter().map(|r| f64::from(f(&r.summary).unwrap_or(0))).collect()
    };
    let (s_ldi, f_ldi) = (of(0, |s| s.ldi), of(1, |s| s.ldi));
    let (s_fr1, f_fr1) = (of(0, |s| s.train_failures), of(1, |s| s.train_failures));
    let mut rng = rng_for(seed, &[stream::CALIBRATE, tag]);
    Ok(PointResult {
        fsl_ldi: t_interval(&f_ldi),
        fsl_fr1: t_interval(&f_fr1),
        ldi_ratio: ratio(&s_ldi, &f_ldi, &mut rng),
        fr1_ratio: ratio(&s_fr1, &f_fr1, &mut rng),
    })
}

/// The analysis around `inputs.cfg` (its place in `space`), `runs` runs of each method
/// from `seed` at every point, each key a `step` (a share of its range) each way;
/// `progress` is called after every point.
pub fn sensitivity(
    inputs: &Inputs,
    space: &Space,
    runs: u32,
    seed: u64,
    step: f64,
    progress: &(dyn Fn() + Sync),
) -> Result<Sensitivity, InputError> {
    let u0 = space.base_unit(&inputs.cfg, "--config")?;
    let base = point(inputs, space.config(&inputs.cfg, &u0)?, runs, seed, 0)?;
    progress();
    let mut keys = Vec::new();
    for (k, p) in space.params.iter().enumerate() {
        let side = |sign: f64, tag: u64| -> Result<Option<(f64, PointResult)>, InputError> {
            let mut u = u0.clone();
            u[k] = (u0[k] + sign * step).clamp(0.0, 1.0);
            let out = if (u[k] - u0[k]).abs() < 1e-12 {
                None
            } else {
                Some((p.value(u[k]), point(inputs, space.config(&inputs.cfg, &u)?, runs, seed, tag)?))
            };
            progress();
            Ok(out)
        };
        let low = side(-1.0, 2 * k as u64 + 1)?;
        let high = side(1.0, 2 * k as u64 + 2)?;
        keys.push(KeyEffect { key: p.key.clone(), base: p.value(u0[k]), low, high });
    }
    Ok(Sensitivity { runs, seed, step, base, keys })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ratio_interval_covers_the_ratio_and_pairs_the_runs() {
        let mut rng = rng_for(1, &[]);
        // Paired runs: SFSL always half of FSL, so every resample's ratio is 0.5.
        let fsl: Vec<f64> = (1..=30).map(|k| f64::from(k) * 10.0).collect();
        let sfsl: Vec<f64> = fsl.iter().map(|v| v / 2.0).collect();
        let r = ratio(&sfsl, &fsl, &mut rng);
        assert!((r.value - 0.5).abs() < 1e-12 && (r.lo - 0.5).abs() < 1e-12 && (r.hi - 0.5).abs() < 1e-12, "{r:?}");
        // Unpaired noise: the interval is around the ratio of the means.
        let noisy: Vec<f64> = fsl.iter().enumerate().map(|(k, v)| v * if k % 2 == 0 { 0.4 } else { 0.8 }).collect();
        let r = ratio(&noisy, &fsl, &mut rng);
        assert!(r.lo < r.value && r.value < r.hi && r.lo > 0.4 && r.hi < 0.8, "{r:?}");
        let t = t_interval(&[1.0, 2.0, 3.0]);
        // mean 2, sd 1, t(2) = 4.303: half-width 4.303 / sqrt(3).
        assert!((t.value - 2.0).abs() < 1e-12 && (t.hi - 2.0 - 4.302652729911275 / 3f64.sqrt()).abs() < 1e-9, "{t:?}");
    }

    #[test]
    fn each_key_moves_alone_and_the_edges_are_skipped() {
        let inputs = Inputs::for_tests("arenas/paper-length/test-1.toml");
        // step_cm's range starts at the default (1 cm): its low side is the edge.
        let text = "[[param]]\nkey = \"robot.step_cm\"\nmin = 1.0\nmax = 2.0\nscale = \"linear\"\n";
        let space = Space::parse(std::path::Path::new("s.toml"), text).unwrap();
        let s = sensitivity(&inputs, &space, 3, 1001, 0.25, &|| {}).unwrap();
        let k = &s.keys[0];
        assert!(k.low.is_none() && k.base == 1.0);
        let (v, high) = k.high.as_ref().unwrap();
        assert_eq!(*v, 1.25);
        assert_ne!(high, &s.base, "a longer step learns otherwise");
        assert!(s.base.fsl_ldi.lo <= s.base.fsl_ldi.value && s.base.fsl_ldi.value <= s.base.fsl_ldi.hi);
    }
}
