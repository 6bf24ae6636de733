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

/// A paired one-sided test: the chance of differences at least this far above 0 (and
/// below it) if the paired medians were equal.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Paired {
    /// Pairs compared (pairs that differ, for the signed-rank test).
    pub n: usize,
    /// The one-sided p of "a is larger than b" (a's values above b's).
    pub p_greater: f64,
    /// The one-sided p of "a is smaller than b".
    pub p_less: f64,
}

/// The Wilcoxon signed-rank test of the differences a_i - b_i (paired by index: the same
/// run seed), with the normal approximation, a continuity correction of 1/2 and the
/// tie correction; zero differences are dropped (Wilcoxon's convention). None with fewer
/// than two pairs or different lengths; with no difference at all both p are 1.
pub fn wilcoxon_signed_rank(a: &[f64], b: &[f64]) -> Option<Paired> {
    if a.len() != b.len() || a.len() < 2 {
        return None;
    }
    let mut d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).filter(|v| *v != 0.0 && v.is_finite()).collect();
    let n = d.len();
    if n == 0 {
        return Some(Paired { n, p_greater: 1.0, p_less: 1.0 });
    }
    d.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
    let (mut w_plus, mut tie_term, mut i) = (0.0, 0.0, 0);
    while i < n {
        let mut j = i;
        while j + 1 < n && d[j + 1].abs() == d[i].abs() {
            j += 1;
        }
        let r = (i + j) as f64 / 2.0 + 1.0;
        w_plus += d[i..=j].iter().filter(|v| **v > 0.0).count() as f64 * r;
        let t = (j - i + 1) as f64;
        tie_term += t * t * t - t;
        i = j + 1;
    }
    let nf = n as f64;
    let mu = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
    if var <= 0.0 {
        return Some(Paired { n, p_greater: 1.0, p_less: 1.0 });
    }
    let upper = |z: f64| Normal::new(0.0, 1.0).map_or(f64::NAN, |d| 1.0 - d.cdf(z));
    let sd = var.sqrt();
    Some(Paired {
        n,
        p_greater: upper((w_plus - mu - 0.5) / sd).clamp(0.0, 1.0),
        p_less: upper((mu - w_plus - 0.5) / sd).clamp(0.0, 1.0),
    })
}

/// `v` to `digits` significant digits (at least 1; trailing zeros dropped), in exponent
/// form when tiny or huge.
pub fn significant(v: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() < 0.01 || v.abs() >= 1e5 {
        return format!("{v:.prec$e}", prec = digits - 1);
    }
    let decimals = (digits as i32 - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ten pairs worked by hand: differences 1..10, all positive but the one of 3.
    /// W+ = 55 - 3 = 52, mu = 27.5, var = 96.25: z = (52 - 27.5 - 0.5) / 9.811 = 2.446,
    /// p(greater) = 0.0072; and the other way, z = (27.5 - 52 - 0.5) / 9.811 = -2.548: p = 0.9946.
    #[test]
    fn signed_rank_hand_worked() {
        let a: Vec<f64> = (1..=10).map(f64::from).collect();
        let mut b = vec![0.0; 10];
        b[2] = 6.0; // a - b = -3 for the third pair
        let p = wilcoxon_signed_rank(&a, &b).unwrap();
        assert_eq!(p.n, 10);
        assert!((p.p_greater - 0.00722).abs() < 2e-5, "{p:?}");
        assert!((p.p_less - 0.99459).abs() < 2e-5, "{p:?}");
        // Equal samples: no evidence either way.
        assert_eq!(wilcoxon_signed_rank(&a, &a).unwrap().p_greater, 1.0);
        assert!(wilcoxon_signed_rank(&a[..1], &b[..1]).is_none());
    }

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
