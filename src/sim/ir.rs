//! The e-puck's infrared sensors (Section 3.1, Eq. 7): placement, the Webots response
//! table scaled to the paper's 0..3500, and its noise.

use rand::Rng;
use rand_distr::StandardNormal;

/// Sensor angles from the heading, degrees, counter-clockwise positive (ps0..ps7).
pub const SENSOR_ANGLES_DEG: [f64; 8] = [-17.0, -46.0, -90.0, -151.0, 151.0, 90.0, 46.0, 17.0];

/// (cos, sin) of each sensor angle.
pub static SENSOR_DIRS: std::sync::LazyLock<[(f64, f64); 8]> =
    std::sync::LazyLock::new(|| SENSOR_ANGLES_DEG.map(|a| (a.to_radians().cos(), a.to_radians().sin())));

/// Farthest distance that gives a non-zero reading (cm).
pub const IR_RANGE_CM: f64 = 5.0;

/// Largest raw value.
pub const IR_MAX: f64 = 3500.0;

/// Webots' e-puck table, scaled by 3500/4095: distance (cm), value, relative noise sd.
pub const IR_TABLE: [(f64, f64, f64); 8] = [
    (0.0, 3500.0, 0.002),
    (0.5, 1823.0, 0.003),
    (1.0, 1253.0, 0.007),
    (1.5, 514.0, 0.04),
    (2.0, 328.0, 0.015),
    (3.0, 201.0, 0.024),
    (4.0, 135.0, 0.029),
    (5.0, 0.0, 0.0),
];

/// Noise-free value and relative noise sd at distance `d` (piecewise linear; 0 beyond
/// the last row, 3500 at contact).
pub fn response(d: f64) -> (f64, f64) {
    if !d.is_finite() || d >= IR_TABLE[IR_TABLE.len() - 1].0 {
        return (0.0, 0.0);
    }
    if d <= 0.0 {
        return (IR_TABLE[0].1, IR_TABLE[0].2);
    }
    // The row below `d`, found from the table's spacing (every 0.5 cm up to 2, then every
    // cm) instead of a search whose exit a predictor guesses badly when readings vary:
    // the same row, so the same interpolation (a test compares it with the search).
    let i = if d < 2.0 { (d * 2.0) as i64 } else { d as i64 + 2 } as usize;
    let (d0, v0, n0) = IR_TABLE[i];
    let (d1, v1, n1) = IR_TABLE[i + 1];
    let f = (d - d0) / (d1 - d0);
    (v0 + f * (v1 - v0), n0 + f * (n1 - n0))
}

/// [`response`] by a search of the table's rows (the reference of the tests).
#[cfg(test)]
fn response_searched(d: f64) -> (f64, f64) {
    if !d.is_finite() || d >= IR_TABLE[IR_TABLE.len() - 1].0 {
        return (0.0, 0.0);
    }
    if d <= 0.0 {
        return (IR_TABLE[0].1, IR_TABLE[0].2);
    }
    for w in IR_TABLE.windows(2) {
        let (d0, v0, n0) = w[0];
        let (d1, v1, n1) = w[1];
        if d < d1 {
            let f = (d - d0) / (d1 - d0);
            return (v0 + f * (v1 - v0), n0 + f * (n1 - n0));
        }
    }
    (0.0, 0.0)
}

/// A reading at the table's distance `d` (None: nothing within range), with optional
/// noise, its relative sd the table's times `noise_scale`.
pub fn reading<R: Rng + ?Sized>(d: Option<f64>, noise: bool, noise_scale: f64, rng: &mut R) -> f64 {
    let Some(d) = d else { return 0.0 };
    let (v, rel) = response(d);
    if !noise || v <= 0.0 || rel <= 0.0 {
        return v;
    }
    let z: f64 = rng.sample(StandardNormal);
    (v + z * (rel * noise_scale) * v).clamp(0.0, IR_MAX)
}

/// The three groups of Eq. 7 from the eight readings.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Groups {
    /// S_left = max(ps5, ps6).
    pub left: f64,
    /// S_front = max(ps0, ps7).
    pub front: f64,
    /// S_right = max(ps1, ps2).
    pub right: f64,
}

/// One group of Eq. 7: its name (the demonstration files' `s_NAME` column, the fuzzy
/// inputs and the C export name it by it), the sensors whose maximum it is, and where
/// [`Groups`] keeps it.
#[derive(Clone, Copy)]
pub struct Group {
    /// The group's name: "left", "front", "right".
    pub name: &'static str,
    /// The sensors ps0..ps7 whose largest reading the group is.
    pub sensors: &'static [usize],
    /// The group's value in a [`Groups`].
    pub get: fn(&Groups) -> f64,
    /// Sets the group's value in a [`Groups`].
    pub set: fn(&mut Groups, f64),
}

impl std::fmt::Debug for Group {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Group").field("name", &self.name).field("sensors", &self.sensors).finish_non_exhaustive()
    }
}

/// Eq. 7, the one statement of the groups (in the order of the demonstration files'
/// columns): a new group is a field of [`Groups`] and a line here.
pub const GROUPS: [Group; 3] = [
    Group { name: "left", sensors: &[5, 6], get: |g| g.left, set: |g, v| g.left = v },
    Group { name: "front", sensors: &[0, 7], get: |g| g.front, set: |g, v| g.front = v },
    Group { name: "right", sensors: &[1, 2], get: |g| g.right, set: |g, v| g.right = v },
];

impl Groups {
    /// Eq. 7: front = max(ps0, ps7), right = max(ps1, ps2), left = max(ps5, ps6).
    pub fn from_readings(ps: &[f64; 8]) -> Groups {
        let mut g = Groups::default();
        for d in &GROUPS {
            let v = d.sensors.iter().fold(f64::NEG_INFINITY, |m, &i| m.max(ps[i]));
            (d.set)(&mut g, v);
        }
        g
    }

    /// The groups' values in the order of [`GROUPS`].
    pub fn values(&self) -> [f64; GROUPS.len()] {
        GROUPS.map(|d| (d.get)(self))
    }

    /// Whether any group reaches the detection threshold (subsumption).
    pub fn detects(&self, threshold: f64) -> bool {
        GROUPS.iter().any(|d| (d.get)(self) >= threshold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn table_rows_and_interpolation() {
        assert_eq!(response(0.0).0, 3500.0);
        assert_eq!(response(1.0).0, 1253.0);
        assert_eq!(response(4.0).0, 135.0);
        assert_eq!(response(5.0).0, 0.0);
        assert_eq!(response(7.0).0, 0.0);
        // Halfway between 1.0 (1253) and 1.5 (514).
        assert!((response(1.25).0 - 883.5).abs() < 1e-9);
        assert!((response(1.25).1 - 0.0235).abs() < 1e-12);
        // Between 4 and 5: 135 -> 0.
        assert!((response(4.5).0 - 67.5).abs() < 1e-9);
    }

    #[test]
    fn the_row_by_spacing_is_the_row_by_search() {
        let mut ds: Vec<f64> = (0..=600_000).map(|i| i as f64 * 1e-5).collect();
        // Every row's distance, and the floats on either side of it.
        for &(d, _, _) in &IR_TABLE {
            ds.extend([d, f64::from_bits(d.to_bits().wrapping_sub(1)), f64::from_bits(d.to_bits() + 1)]);
        }
        ds.extend([-0.0, -1.0, 1e300, f64::INFINITY, f64::NAN, f64::MIN_POSITIVE]);
        for d in ds {
            let (a, b) = (response(d), response_searched(d));
            assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "{d}");
        }
    }

    #[test]
    fn response_is_monotone_non_increasing() {
        let mut prev = f64::INFINITY;
        for i in 0..=600 {
            let v = response(i as f64 * 0.01).0;
            assert!(v <= prev);
            prev = v;
        }
    }

    #[test]
    fn noise_off_is_exact_and_noise_on_is_clamped() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        assert_eq!(reading(Some(1.0), false, 1.0, &mut rng), 1253.0);
        assert_eq!(reading(None, true, 1.0, &mut rng), 0.0);
        let mut sum = 0.0;
        for _ in 0..2000 {
            let v = reading(Some(0.0), true, 1.0, &mut rng);
            assert!((0.0..=IR_MAX).contains(&v));
            sum += v;
        }
        // The mean of a clamped symmetric noise at 3500 lies below 3500.
        assert!(sum / 2000.0 < 3500.0 && sum / 2000.0 > 3490.0);
        let vs: Vec<f64> = (0..4000).map(|_| reading(Some(1.5), true, 1.0, &mut rng)).collect();
        let mean = vs.iter().sum::<f64>() / vs.len() as f64;
        let sd = (vs.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / vs.len() as f64).sqrt();
        assert!((mean - 514.0).abs() < 3.0, "{mean}");
        assert!((sd - 0.04 * 514.0).abs() < 2.0, "{sd}");
    }

    #[test]
    fn groups_follow_eq7() {
        let ps = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0];
        let g = Groups::from_readings(&ps);
        assert_eq!((g.left, g.front, g.right), (70.0, 80.0, 30.0));
        assert!(g.detects(70.0));
        assert!(!g.detects(81.0));
    }
}
