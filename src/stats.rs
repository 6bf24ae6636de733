//! Statistics for the tables: mean, standard deviation, the 95% interval of the mean
//! (Student's t), Welch's unequal-variance t-test and the Mann-Whitney U test (normal
//! approximation with tie correction).

use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// Summary of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Values summarised.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1); NaN below two values.
    pub sd: f64,
    /// Half-width of the 95% interval of the mean; NaN below two values.
    pub ci95: f64,
}

/// The mean (NaN for none).
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() { f64::NAN } else { x.iter().sum::<f64>() / x.len() as f64 }
}

/// Sample variance (n - 1 in the denominator).
pub fn variance(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64
}

/// Mean and 95% half-width of `x`.
pub fn summarize(x: &[f64]) -> Summary {
    let n = x.len();
    let sd = variance(x).sqrt();
    let ci95 = if n >= 2 {
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(f64::NAN, |d| d.inverse_cdf(0.975));
        t * sd / (n as f64).sqrt()
    } else {
        f64::NAN
    };
    Summary { n, mean: mean(x), sd, ci95 }
}

/// A two-sided test result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Significance {
    /// The test statistic (t or U).
    pub statistic: f64,
    /// The two-sided p-value.
    pub p: f64,
}

/// Welch's t-test of equal means; t = (mean_a - mean_b) / sqrt(va/na + vb/nb) with the
/// Welch-Satterthwaite degrees of freedom. Two identical constant samples give p = 1.
pub fn welch(a: &[f64], b: &[f64]) -> Option<Significance> {
    if a.len() < 2 || b.len() < 2 {
        return None;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (va, vb) = (variance(a) / na, variance(b) / nb);
    let diff = mean(a) - mean(b);
    let se2 = va + vb;
    if se2 == 0.0 {
        return Some(Significance {
            statistic: if diff == 0.0 { 0.0 } else { diff.signum() * f64::INFINITY },
            p: if diff == 0.0 { 1.0 } else { 0.0 },
        });
    }
    let t = diff / se2.sqrt();
    let df = se2 * se2 / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
    let dist = StudentsT::new(0.0, 1.0, df).ok()?;
    let p = 2.0 * (1.0 - dist.cdf(t.abs()));
    Some(Significance { statistic: t, p: p.clamp(0.0, 1.0) })
}

/// Mann-Whitney U of sample `a` against `b` (U of a = sum of a's ranks - na(na+1)/2),
/// with a two-sided p from the normal approximation, tie-corrected, with continuity
/// correction.
pub fn mann_whitney(a: &[f64], b: &[f64]) -> Option<Significance> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let (na, nb) = (a.len(), b.len());
    let mut all: Vec<(f64, usize)> = a.iter().map(|&v| (v, 0)).chain(b.iter().map(|&v| (v, 1))).collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    let n = all.len();
    let mut ranks = vec![0.0; n];
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && all[j + 1].0 == all[i].0 {
            j += 1;
        }
        let r = (i + j) as f64 / 2.0 + 1.0;
        for rk in &mut ranks[i..=j] {
            *rk = r;
        }
        let t = (j - i + 1) as f64;
        tie_term += t * t * t - t;
        i = j + 1;
    }
    let ra: f64 = all.iter().zip(&ranks).filter(|((_, g), _)| *g == 0).map(|(_, r)| r).sum();
    let (naf, nbf, nf) = (na as f64, nb as f64, n as f64);
    let u = ra - naf * (naf + 1.0) / 2.0;
    let mu = naf * nbf / 2.0;
    let var = naf * nbf / 12.0 * ((nf + 1.0) - tie_term / (nf * (nf - 1.0)).max(1.0));
    if var <= 0.0 {
        return Some(Significance { statistic: u, p: 1.0 });
    }
    let z = ((u - mu).abs() - 0.5).max(0.0) / var.sqrt();
    let p = Normal::new(0.0, 1.0).map_or(f64::NAN, |d| 2.0 * (1.0 - d.cdf(z)));
    Some(Significance { statistic: u, p: p.clamp(0.0, 1.0) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_hand_computed() {
        let s = summarize(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        // Sum of squares 32, n - 1 = 7.
        assert!((s.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        // t(0.975, 7) = 2.364624.
        assert!((s.ci95 - 2.364_624 * s.sd / 8f64.sqrt()).abs() < 1e-5);
        assert!(summarize(&[1.0]).ci95.is_nan());
    }

    #[test]
    fn welch_hand_computed() {
        // a: mean 2, var 1; b: mean 5, var 2.5 (n = 3, 5... computed by hand).
        let a = [1.0, 2.0, 3.0];
        let b = [3.0, 4.0, 5.0, 6.0, 7.0];
        let t = welch(&a, &b).unwrap();
        // se^2 = 1/3 + 2.5/5 = 0.8333; t = -3 / 0.91287 = -3.28634.
        assert!((t.statistic + 3.286_335).abs() < 1e-5, "{t:?}");
        // df = 0.69444 / (0.11111/2 + 0.25/4) = 5.8824; two-sided p = 0.01728 (R: t.test).
        assert!((t.p - 0.0173).abs() < 5e-4, "{t:?}");
        assert_eq!(welch(&[1.0, 1.0], &[1.0, 1.0]).unwrap().p, 1.0);
        assert!(welch(&[1.0], &[1.0, 2.0]).is_none());
    }

    #[test]
    fn mann_whitney_hand_computed() {
        // a ranks 1, 2, 4 -> R = 7, U = 7 - 6 = 1; b ranks 3, 5, 6.
        let t = mann_whitney(&[1.0, 2.0, 4.0], &[3.0, 5.0, 6.0]).unwrap();
        assert_eq!(t.statistic, 1.0);
        // mu = 4.5, var = 9 * 7 / 12 = 5.25, z = (3.5 - 0.5) / 2.2913 = 1.3093, p = 0.1904.
        assert!((t.p - 0.1904).abs() < 1e-3, "{t:?}");
        // Ties get mid-ranks: a = [1, 2, 2], b = [2, 3]: ranks 1, 3, 3 | 3, 5.
        let t = mann_whitney(&[1.0, 2.0, 2.0], &[2.0, 3.0]).unwrap();
        assert_eq!(t.statistic, 7.0 - 6.0);
    }
}
