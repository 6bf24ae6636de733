//! `sfsl profile`: what a calibration pins down. For each key of a space, the objective
//! of the calibration ([`super::objective`]) along the key's whole range with every other
//! key at the centre (a calibrated point), on one block of seeds for every point (common
//! random numbers, so that the profile's shape is not the seeds'); and the objective's
//! noise at the centre over several disjoint blocks.
//!
//! A key is **identified** when its profile leaves the noise band (J at the centre, on
//! the profiles' seeds, plus twice the sd between blocks) on both sides of the band's
//! interval within the range (the interval's ends are where the profile, its points
//! joined by straight lines, crosses the band's top); **bounded below** or **above** when it leaves on one side only (the
//! other side is a ridge: anything beyond is as good); **not identified** when the whole
//! range is within the band. The band is conservative: the profile's points share their
//! seeds, so their differences vary less than the blocks do.
//!
//! Another calibrated point (`--compare`) is placed on each profile: whether its value lies
//! within this profile's band interval is the test of two calibrations agreeing.

use serde::Serialize;

use super::objective::{Measured, objective};
use super::space::Space;
use crate::config::Config;
use crate::error::InputError;
use crate::experiment::setup::Inputs;

/// The settings of a profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ProfileSettings {
    /// Points along each key's range (its ends included).
    pub points: u32,
    /// FSL runs a point.
    pub runs: u32,
    /// The first seed.
    pub seed: u64,
    /// Seed blocks the centre is evaluated on, for the band (the first is the profiles').
    pub noise_blocks: u32,
}

/// One point of a profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfilePoint {
    /// Its place in the key's range, in [0, 1].
    pub unit: f64,
    /// The key's value there.
    pub value: f64,
    /// FSL's means there.
    pub measured: Measured,
    /// The objective.
    pub objective: f64,
}

/// What a profile says of its key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The profile leaves the band on both sides.
    Identified,
    /// It leaves the band below only: values above are as good.
    BoundedBelow,
    /// It leaves the band above only: values below are as good.
    BoundedAbove,
    /// The whole range is within the band.
    NotIdentified,
}

impl Verdict {
    /// Words for the report.
    pub fn words(self) -> &'static str {
        match self {
            Verdict::Identified => "identified",
            Verdict::BoundedBelow => "bounded below (a ridge above)",
            Verdict::BoundedAbove => "bounded above (a ridge below)",
            Verdict::NotIdentified => "not identified (flat)",
        }
    }
}

/// One key's profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyProfile {
    /// The key.
    pub key: String,
    /// Its value at the centre.
    pub centre: f64,
    /// The points, in the range's order.
    pub points: Vec<ProfilePoint>,
    /// The least objective along the profile (the centre's included): below the centre's
    /// by more than the band, the centre is not the optimum along this key.
    pub best: f64,
    /// The values whose objective is within the band of the centre's: the least and
    /// largest (the centre's own value included).
    pub within: (f64, f64),
    /// The share of the range (in its scale) between them.
    pub within_share: f64,
    /// What the profile says.
    pub verdict: Verdict,
    /// The compared point's value of the key, and whether it lies within `within`.
    pub compare: Option<(f64, bool)>,
}

/// A profile of every key of a space around a centre.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// The settings.
    pub settings: ProfileSettings,
    /// The objective at the centre on each seed block.
    pub noise: Vec<f64>,
    /// FSL's means at the centre on the profiles' block.
    pub centre: Measured,
    /// The band: twice the sd of `noise`.
    pub band: f64,
    /// Every key's profile, in the space's order.
    pub keys: Vec<KeyProfile>,
}

/// Where the piecewise-linear profile `line` (sorted by unit) crosses `top` going from the
/// in-band point at `from` one grid step in direction `dir` (-1 below, +1 above): `from`
/// itself when the neighbour is in the band too or there is none.
fn crossing(line: &[(f64, f64)], from: f64, top: f64, dir: i32) -> f64 {
    let Some(i) = line.iter().position(|p| p.0 == from) else { return from };
    let j = if dir < 0 { i.checked_sub(1) } else { Some(i + 1).filter(|&j| j < line.len()) };
    match j.map(|j| line[j]) {
        Some((u, v)) if v > top && line[i].1 <= top => {
            let t = (top - line[i].1) / (v - line[i].1);
            from + t * (u - from)
        }
        _ => from,
    }
}

/// The profile of every key of `space` around `centre` (a configuration inside the
/// space's ranges), with `compare`'s values placed on it; `progress` is called after
/// every evaluation.
pub fn profile(
    inputs: &Inputs,
    space: &Space,
    centre: &Config,
    compare: Option<&Config>,
    settings: ProfileSettings,
    progress: &(dyn Fn() + Sync),
) -> Result<Profile, InputError> {
    let ProfileSettings { points, runs, seed, noise_blocks } = settings;
    let u0 = space.base_unit(centre, "--config")?;
    let score = |m: &Measured| objective(m, space.goal()).total;
    let mut noise = Vec::new();
    let mut centre_m = None;
    for b in 0..noise_blocks {
        let m = Measured::of_fsl(inputs, space.config(centre, &u0)?, seed + u64::from(b) * u64::from(runs), runs)?;
        noise.push(score(&m));
        centre_m.get_or_insert(m);
        progress();
    }
    let centre_m = centre_m.ok_or_else(|| InputError::invalid("--noise-blocks".as_ref(), "at least one block"))?;
    let band = if noise.len() > 1 { 2.0 * crate::stats::summarize(&noise).sd } else { 0.0 };
    let cmp_unit = compare.map(|c| space.unit_of(c));
    let mut keys = Vec::new();
    for (k, p) in space.params.iter().enumerate() {
        let mut pts = Vec::new();
        for i in 0..points {
            let mut u = u0.clone();
            u[k] = f64::from(i) / f64::from(points - 1);
            let m = Measured::of_fsl(inputs, space.config(centre, &u)?, seed, runs)?;
            pts.push(ProfilePoint { unit: u[k], value: p.value(u[k]), measured: m, objective: score(&m) });
            progress();
        }
        let best = pts.iter().map(|q| q.objective).fold(noise[0], f64::min);
        // Against the centre's J on the same seeds (the minimum of the profile's noisy
        // points would be biased low).
        let top = noise[0] + band;
        let inside: Vec<&ProfilePoint> = pts.iter().filter(|q| q.objective <= top).collect();
        let lo_grid = inside.iter().map(|q| q.unit).fold(u0[k], f64::min);
        let hi_grid = inside.iter().map(|q| q.unit).fold(u0[k], f64::max);
        let below = pts.iter().any(|q| q.unit < lo_grid && q.objective > top);
        let above = pts.iter().any(|q| q.unit > hi_grid && q.objective > top);
        // The band's ends between grid points: where the profile (the points and the
        // centre, joined by straight lines) crosses the band's top.
        let mut line: Vec<(f64, f64)> = pts.iter().map(|q| (q.unit, q.objective)).collect();
        line.push((u0[k], noise[0]));
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        let lo_u = crossing(&line, lo_grid, top, -1);
        let hi_u = crossing(&line, hi_grid, top, 1);
        let verdict = match (below, above) {
            (true, true) => Verdict::Identified,
            (true, false) => Verdict::BoundedBelow,
            (false, true) => Verdict::BoundedAbove,
            (false, false) => Verdict::NotIdentified,
        };
        let compare = cmp_unit.as_ref().map(|cu| (p.value(cu[k]), (lo_u - 1e-9..=hi_u + 1e-9).contains(&cu[k])));
        keys.push(KeyProfile {
            key: p.key.clone(),
            centre: p.value(u0[k]),
            points: pts,
            best,
            within: (p.value(lo_u), p.value(hi_u)),
            within_share: hi_u - lo_u,
            verdict,
            compare,
        });
    }
    Ok(Profile { settings, noise, centre: centre_m, band, keys })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_that_changes_nothing_is_flat_and_the_step_is_bounded() {
        let inputs = Inputs::for_tests("arenas/paper-scale/test-2.toml");
        // `init.scaled_k` is read by no FSL run: its profile is one value, flat. The step
        // moves learning and the routes a great deal over 0.4..2.5 cm.
        let text = "[routes]\nmin_reached = 0.95\npenalty = 20.0\n\
                    [[param]]\nkey = \"init.scaled_k\"\nmin = 0.5\nmax = 2.0\nscale = \"linear\"\n\
                    [[param]]\nkey = \"robot.step_cm\"\nmin = 0.4\nmax = 2.5\nscale = \"linear\"\n";
        let space = Space::parse(std::path::Path::new("s.toml"), text).unwrap();
        let settings = ProfileSettings { points: 3, runs: 4, seed: 1, noise_blocks: 3 };
        let other = crate::experiment::sweep::set_param(&inputs.cfg, "robot.step_cm", "2.5").unwrap();
        let p = profile(&inputs, &space, &inputs.cfg, Some(&other), settings, &|| {}).unwrap();
        assert_eq!(p.noise.len(), 3);
        let flat = &p.keys[0];
        assert!(flat.points.iter().all(|q| q.objective == flat.points[0].objective), "{flat:?}");
        assert_eq!((flat.verdict, flat.within_share), (Verdict::NotIdentified, 1.0));
        assert_eq!(flat.compare, Some((1.0, true)));
        let step = &p.keys[1];
        let values: Vec<f64> = step.points.iter().map(|q| q.value).collect();
        assert!(values.iter().zip([0.4, 1.45, 2.5]).all(|(a, b)| (a - b).abs() < 1e-12), "{values:?}");
        assert!(step.points.iter().any(|q| q.objective != step.points[0].objective), "{step:?}");
        // The centre (the default 1 cm) at its own value; the other point's 2.5 cm judged
        // against the band's interval.
        assert_eq!(step.centre, 1.0);
        assert_eq!(step.compare.map(|c| c.0), Some(2.5));
        assert!(step.within.0 <= 1.0 && 1.0 <= step.within.1);
    }

    #[test]
    fn the_bands_ends_are_interpolated_between_grid_points() {
        // J 1.0 at 0, 0.2 at 0.5 (in the band up to 0.4), 0.6 at 1: the band's top 0.4 is
        // crossed at 0.375 below (a quarter of the way back from 0.5) and 0.75 above.
        let line = [(0.0, 1.0), (0.5, 0.2), (1.0, 0.6)];
        assert!((crossing(&line, 0.5, 0.4, -1) - 0.375).abs() < 1e-12);
        assert!((crossing(&line, 0.5, 0.4, 1) - 0.75).abs() < 1e-12);
        // A neighbour in the band, or none: the grid point itself.
        assert_eq!(crossing(&line, 0.5, 2.0, 1), 0.5);
        assert_eq!(crossing(&line, 0.0, 2.0, -1), 0.0);
    }
}
