//! What a calibration becomes: the calibrated configuration (`paper-fsl.toml`, with a
//! header that says how it was found), the trace of every evaluation (`trace.csv`; the
//! state `calibration.json` holds the same in JSON and is what `--resume` reads), the
//! convergence figure and `report.md`. Nothing here depends on the time or the machine,
//! so a resumed calibration writes the same bytes as one that never stopped.

use std::fmt::Write as _;

use crate::config::Config;
use crate::experiment::{Evaluation, Outcome, Phase, Space};

/// The state file of a calibration directory (what `--resume` reads).
pub const CALIBRATION_STATE: &str = "calibration.json";

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 { (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt() } else { f64::NAN };
    (m, sd)
}

use crate::experiment::calibrate::space::four_digits as num;

fn opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.1}"))
}

/// `trace.csv`: one row per evaluation, its phase, seeds, point, values, FSL's means and
/// the objective.
pub fn trace_csv(space: &Space, evals: &[Evaluation]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let mut head: Vec<String> = ["index", "phase", "first_seed", "runs"].map(String::from).to_vec();
    head.extend(space.params.iter().map(|p| p.key.clone()));
    head.extend(
        [
            "ldi",
            "failure_rate_1",
            "failure_rate_2",
            "distance_cm",
            "early_failures",
            "reached",
            "routes",
            "objective",
            "penalty",
            "error",
        ]
        .map(String::from),
    );
    let _ = w.write_record(&head);
    for e in evals {
        let mut row = vec![
            e.index.to_string(),
            format!("{:?}", e.phase).to_lowercase(),
            e.first_seed.to_string(),
            e.runs.to_string(),
        ];
        row.extend(e.values.iter().map(|v| format!("{v:?}")));
        match &e.measured {
            Some(m) => row.extend([
                format!("{:?}", m.ldi),
                format!("{:?}", m.failure_rate_1),
                format!("{:?}", m.failure_rate_2),
                m.distance_cm.map_or(String::new(), |d| format!("{d:?}")),
                format!("{:?}", m.early_failures),
                format!("{:?}", m.reached),
                format!("{:?}", m.routes),
            ]),
            None => row.extend(std::iter::repeat_n(String::new(), 7)),
        }
        row.extend([format!("{:?}", e.terms.total), format!("{:?}", e.penalty), e.error.clone().unwrap_or_default()]);
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// `paper-fsl.toml`: the chosen configuration, every key, under a header that says how
/// it was found.
pub fn calibration_config(space: &Space, o: &Outcome, command: &str) -> Result<String, crate::error::ValueError> {
    let e = &o.state.evaluations[o.chosen];
    let mut h = String::new();
    let words = space.target.words();
    let (first, rest) = words.split_once(", ").unwrap_or((&words, ""));
    let whose = if space.targets_the_paper() { "the paper's (Table 1: " } else { "the space's target (" };
    let _ = writeln!(h, "# The configuration that brings FSL's row nearest {whose}{first},");
    let _ = writeln!(h, "# {rest}), found by");
    let _ = writeln!(h, "#     {command}");
    let _ = writeln!(
        h,
        "# {} evaluations of {} runs ({}), calibration seeds {}..{}; the chosen point is the best",
        o.state.key.settings.budget,
        o.state.key.settings.runs,
        o.state.key.settings.optimiser.name(),
        o.state.key.settings.seed,
        e.first_seed + u64::from(e.runs) - 1
    );
    let _ = writeln!(
        h,
        "# of {} finalists re-evaluated on {} runs (seeds {}..{}).",
        o.state.evaluations.iter().filter(|e| e.phase == crate::experiment::Phase::Reevaluate).count(),
        e.runs,
        e.first_seed,
        e.first_seed + u64::from(e.runs) - 1
    );
    if let Some(m) = &e.measured {
        let _ = writeln!(
            h,
            "# There FSL's means: LDI {:.1}, Failure Rate 1 {:.1}, Failure Rate 2 {:.1}{}, distance {} cm,",
            m.ldi,
            m.failure_rate_1,
            m.failure_rate_2,
            fr2_scaled(space, m),
            opt(m.distance_cm),
        );
        let _ = writeln!(h, "# {} test routes reached a run; objective {:.3}.", reached(m), e.terms.total);
    }
    if !space.fixed.is_empty() {
        let _ = writeln!(h, "# Set for every evaluation: {}.", fixed_words(space));
    }
    let _ = writeln!(h, "# The keys searched (the rest are the defaults):");
    for (p, v) in space.params.iter().zip(&e.values) {
        let _ = writeln!(h, "#   {} = {} (searched {}..{}, {:?})", p.key, num(*v), num(p.min), num(p.max), p.scale);
    }
    h.push_str("# Reports use seeds from 1001, which the calibration never used.\n\n");
    Ok(h + &crate::config::toml_text(&o.config)?)
}

/// "3.81 / 4" (or "3.81" when the routes are unknown).
fn reached(m: &crate::experiment::Measured) -> String {
    if m.routes > 0.0 { format!("{:.2} / {}", m.reached, m.routes) } else { format!("{:.2}", m.reached) }
}

/// The space's fixed keys as `key = value` words.
fn fixed_words(space: &Space) -> String {
    space.fixed.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
}

/// The objective's terms in words, for the report and its header.
fn objective_words(space: &Space) -> String {
    let mut s = format!(
        "objective J = Σ w |ln((sim + c) / (paper + c))| over LDI, Failure Rate 1 (c = 1), Failure Rate 2 (c = 1) and distance, weights {}, {}, {}, {}; target {}, {}, {}, {} cm",
        space.weights.ldi,
        space.weights.failure_rate_1,
        space.weights.failure_rate_2,
        space.weights.distance_cm,
        space.target.ldi,
        space.target.failure_rate_1,
        space.target.failure_rate_2,
        space.target.distance_cm
    );
    if space.routes.penalty > 0.0 {
        let _ = write!(
            s,
            "; plus {} × the share of the test routes missed beyond {:.0}% (the paper: every test route reached)",
            space.routes.penalty,
            100.0 * (1.0 - space.routes.min_reached)
        );
    }
    if space.routes.paper_routes > 0.0 {
        let _ = write!(
            s,
            "; Failure Rate 2, a total over the test routes, scaled to the paper's {} routes before it is compared",
            space.routes.paper_routes
        );
    }
    if !space.fixed.is_empty() {
        let _ = write!(s, "; set for every evaluation: {}", fixed_words(space));
    }
    s
}

/// " (2.9 scaled to 2 routes)" when the space scales Failure Rate 2, else nothing.
fn fr2_scaled(space: &Space, m: &crate::experiment::Measured) -> String {
    if space.routes.paper_routes > 0.0 && m.routes > 0.0 {
        format!(" ({:.1} scaled to {} routes)", space.routes.failure_rate_2(m), space.routes.paper_routes)
    } else {
        String::new()
    }
}

/// The line `sfsl calibrate` prints: the chosen evaluation, FSL's means there and the
/// target's row (the paper's, unless the space gives another).
pub fn chosen_line(space: &Space, o: &Outcome) -> String {
    let chosen = &o.state.evaluations[o.chosen];
    let m = chosen.measured.as_ref();
    let p = space.target;
    let whose = if space.targets_the_paper() { "the paper" } else { "the space's target" };
    format!(
        "chosen: evaluation {} (J {:.3} on {} runs): FSL LDI {}, Failure Rate 1 {}, Failure Rate 2 {}{}, distance {} cm, routes {} ({whose}: {:.1}, {:.1}, {}, {:.1}{})\n",
        chosen.index,
        chosen.terms.total,
        chosen.runs,
        m.map_or("-".into(), |m| format!("{:.1}", m.ldi)),
        m.map_or("-".into(), |m| format!("{:.1}", m.failure_rate_1)),
        m.map_or("-".into(), |m| format!("{:.1}", m.failure_rate_2)),
        m.map_or(String::new(), |m| fr2_scaled(space, m)),
        m.and_then(|m| m.distance_cm).map_or("-".into(), |d| format!("{d:.1}")),
        m.map_or("-".into(), reached),
        p.ldi,
        p.failure_rate_1,
        p.failure_rate_2,
        p.distance_cm,
        routes_asked(space),
    )
}

/// "; routes asked: at least 95%" when the space constrains the routes, else nothing.
fn routes_asked(space: &Space) -> String {
    if space.routes.penalty > 0.0 {
        format!("; routes asked: at least {:.0}%", 100.0 * space.routes.min_reached)
    } else {
        String::new()
    }
}

/// `sfsl sensitivity`'s files for DIR: sensitivity.md (the table under `title`),
/// sensitivity.json and the tornado figure.
#[cfg(feature = "figures")]
pub fn sensitivity_files(
    s: &crate::experiment::Sensitivity,
    title: &str,
    dir: &std::path::Path,
) -> Result<Vec<(String, Vec<u8>)>, super::ReportError> {
    let table = sensitivity_table(s, title);
    Ok(vec![
        (
            "sensitivity.md".to_string(),
            format!("# sfsl sensitivity\n\n{table}\n![tornado](tornado.svg)\n").into_bytes(),
        ),
        ("sensitivity.json".to_string(), super::json_bytes(&dir.join("sensitivity.json"), s)?),
        ("tornado.svg".to_string(), super::tornado(s)?.into_bytes()),
    ])
}

/// `report.md`: the space, the objective, its noise, the search, the finalists and the
/// chosen point against the paper.
pub fn markdown(space: &Space, base: &Config, o: &Outcome, command: &str, figure: Option<&str>) -> String {
    let ev = &o.state.evaluations;
    let k = &o.state.key;
    let mut s = String::from("# sfsl calibrate\n\n");
    let _ = writeln!(s, "    {command}\n");
    let _ = writeln!(s, "FSL only, {} runs an evaluation; {}.\n", k.settings.runs, objective_words(space));
    s.push_str("## The space\n\n| key | min | max | scale | start | chosen |\n|---|---:|---:|---|---:|---:|\n");
    let start = space.unit_of(base);
    let chosen = &ev[o.chosen];
    for (i, p) in space.params.iter().enumerate() {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {:?} | {} | {} |",
            p.key,
            num(p.min),
            num(p.max),
            p.scale,
            num(p.value(start[i])),
            num(chosen.values[i])
        );
    }
    let noise: Vec<&Evaluation> = ev.iter().filter(|e| e.phase == Phase::Noise).collect();
    let totals: Vec<f64> = noise.iter().map(|e| e.terms.total).collect();
    let (m, sd) = mean_sd(&totals);
    let _ = writeln!(
        s,
        "\n## The objective's noise\n\nThe start point on {} blocks of {} seeds: J = {m:.3} ± {sd:.3} (sd between blocks).\n",
        noise.len(),
        k.settings.runs
    );
    s.push_str("| seeds | LDI | FR1 | FR2 | distance | routes | J |\n|---|---:|---:|---:|---:|---:|---:|\n");
    for e in &noise {
        row(&mut s, e);
    }
    let search: Vec<&Evaluation> = ev.iter().filter(|e| e.phase == Phase::Search).collect();
    let best = search.iter().min_by(|a, b| a.terms.total.total_cmp(&b.terms.total));
    let _ = writeln!(
        s,
        "\n## The search\n\n{} evaluations by {} on seeds {}..{}; the best J {}.\n",
        search.len(),
        k.settings.optimiser.name(),
        k.settings.seed,
        k.settings.seed + u64::from(k.settings.runs) - 1,
        best.map_or("-".into(), |b| format!("{:.3} (evaluation {})", b.terms.total, b.index))
    );
    if let Some(f) = figure {
        let _ = writeln!(s, "![convergence]({f})\n");
    }
    s.push_str("## The finalists on fresh seeds\n\n| evaluation | seeds | LDI | FR1 | FR2 | distance | routes | J |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
    for e in ev.iter().filter(|e| e.phase == Phase::Reevaluate) {
        let _ = write!(s, "| {}{} ", e.index, if e.index == o.chosen { " (chosen)" } else { "" });
        row(&mut s, e);
    }
    if let Some(mm) = &chosen.measured {
        let _ = writeln!(
            s,
            "\n## The chosen point\n\nFSL there: LDI {:.1}, Failure Rate 1 {:.1}, Failure Rate 2 {:.1}{}, distance {} cm, first ten episodes {:.1} failures, {} routes reached; {} FSL: {}, {}, {}, {} cm{}. Its configuration is `paper-fsl.toml`; reports of it use seeds from 1001.",
            mm.ldi,
            mm.failure_rate_1,
            mm.failure_rate_2,
            fr2_scaled(space, mm),
            opt(mm.distance_cm),
            mm.early_failures,
            reached(mm),
            if space.targets_the_paper() { "the paper's" } else { "the space's target for" },
            space.target.ldi,
            space.target.failure_rate_1,
            space.target.failure_rate_2,
            space.target.distance_cm,
            routes_asked(space)
        );
    }
    s
}

fn row(s: &mut String, e: &Evaluation) {
    let seeds = format!("{}..{}", e.first_seed, e.first_seed + u64::from(e.runs) - 1);
    match &e.measured {
        Some(m) => {
            let _ = writeln!(
                s,
                "| {seeds} | {:.1} | {:.1} | {:.1} | {} | {} | {:.3} |",
                m.ldi,
                m.failure_rate_1,
                m.failure_rate_2,
                opt(m.distance_cm),
                reached(m),
                e.terms.total
            );
        }
        None => {
            let _ = writeln!(s, "| {seeds} | - | - | - | - | - | failed: {} |", e.error.clone().unwrap_or_default());
        }
    }
}

/// The files of a calibration directory (with the figure when built with it).
pub fn calibration_files(
    space: &Space,
    base: &Config,
    o: &Outcome,
    command: &str,
) -> Result<Vec<(String, Vec<u8>)>, super::ReportError> {
    let path = std::path::Path::new(CALIBRATION_STATE);
    let mut files = vec![
        (
            "paper-fsl.toml".to_string(),
            calibration_config(space, o, command)
                .map_err(|e| crate::error::Error::io(path, "write", std::io::Error::other(e)))?
                .into_bytes(),
        ),
        ("trace.csv".to_string(), trace_csv(space, &o.state.evaluations).into_bytes()),
        (CALIBRATION_STATE.to_string(), super::output::json_bytes(path, &o.state)?),
    ];
    #[cfg(feature = "figures")]
    {
        let svg = super::figures::convergence(&o.state.evaluations)?;
        files.push(("convergence.svg".to_string(), svg.into_bytes()));
        files.push(("report.md".to_string(), markdown(space, base, o, command, Some("convergence.svg")).into_bytes()));
    }
    #[cfg(not(feature = "figures"))]
    files.push(("report.md".to_string(), markdown(space, base, o, command, None).into_bytes()));
    Ok(files)
}

/// `sensitivity.md`'s table: each key a step below and above the base, FSL's LDI and
/// Failure Rate 1 and SFSL's ratios to them, each with its 95% interval.
pub fn sensitivity_table(s: &crate::experiment::Sensitivity, title: &str) -> String {
    use crate::experiment::{Estimate, PointResult};
    let e = |x: &Estimate, d: usize| format!("{:.d$} [{:.d$}, {:.d$}]", x.value, x.lo, x.hi);
    let cells = |p: &PointResult| {
        format!("{} | {} | {} | {}", e(&p.fsl_ldi, 1), e(&p.fsl_fr1, 1), e(&p.ldi_ratio, 2), e(&p.fr1_ratio, 2))
    };
    let mut o = format!(
        "{title}: each key a step of {:.0}% of its range below and above the base, {} runs of SFSL and FSL on seeds {}..{} at every point (means with 95% intervals; the ratios are SFSL's mean over FSL's, bootstrap intervals).\n\n",
        s.step * 100.0,
        s.runs,
        s.seed,
        s.seed + u64::from(s.runs) - 1
    );
    o.push_str("| key | value | FSL LDI | FSL FR1 | SFSL/FSL LDI | SFSL/FSL FR1 |\n|---|---:|---|---|---|---|\n");
    let _ = writeln!(o, "| (base) | | {} |", cells(&s.base));
    for k in &s.keys {
        for (side, v) in [("−", &k.low), ("+", &k.high)] {
            match v {
                Some((x, p)) => {
                    let _ = writeln!(o, "| `{}` {side} | {} | {} |", k.key, num(*x), cells(p));
                }
                None => {
                    let _ = writeln!(o, "| `{}` {side} | {} (the range's edge) | | | | |", k.key, num(k.base));
                }
            }
        }
    }
    o
}

/// `profile.md`: the centre's row and noise, each key's profile in one line (its band
/// interval, the share of the range it covers, the verdict, the compared point), the
/// summary of what is identified, and each profile's points.
pub fn profile_markdown(p: &crate::experiment::Profile, command: &str, centre: &str, compare: Option<&str>) -> String {
    use crate::experiment::Verdict;
    let st = &p.settings;
    let mut s = String::from("# sfsl profile\n\n");
    let _ = writeln!(s, "    {command}\n");
    let m = &p.centre;
    let (nm, nsd) = mean_sd(&p.noise);
    let _ = writeln!(
        s,
        "Around {centre}: FSL on seeds {}..{}: LDI {:.1}, Failure Rate 1 {:.1}, Failure Rate 2 {:.1}, distance {} cm, {} routes reached. \
         The objective there on {} blocks of {} seeds: J = {nm:.3} ± {nsd:.3} (sd between blocks); the band is twice the sd, {:.3}, \
         above the centre's J on the profiles' seeds. Every point of every profile is on the first block (common seeds), so the band is conservative.\n",
        st.seed,
        st.seed + u64::from(st.runs) - 1,
        m.ldi,
        m.failure_rate_1,
        m.failure_rate_2,
        opt(m.distance_cm),
        reached(m),
        p.noise.len(),
        st.runs,
        p.band
    );
    let cmp_head = compare.map_or(String::new(), |c| format!(" {c} |"));
    let _ = writeln!(
        s,
        "| key | centre | least J along it | within the band | share of the range | verdict |{cmp_head}\n|---|---:|---:|---|---:|---|{}",
        if compare.is_some() { "---|" } else { "" }
    );
    for k in &p.keys {
        let cmp = k.compare.map_or(String::new(), |(v, inside)| {
            format!(" {} ({}) |", num(v), if inside { "within" } else { "outside" })
        });
        let _ = writeln!(
            s,
            "| `{}` | {} | {:.3} | {} .. {} | {:.0}% | {} |{cmp}",
            k.key,
            num(k.centre),
            k.best,
            num(k.within.0),
            num(k.within.1),
            100.0 * k.within_share,
            k.verdict.words()
        );
    }
    let names = |v: Verdict| -> String {
        let ks: Vec<String> = p.keys.iter().filter(|k| k.verdict == v).map(|k| format!("`{}`", k.key)).collect();
        if ks.is_empty() { "none".into() } else { ks.join(", ") }
    };
    let _ = writeln!(
        s,
        "\n**Identified** (the objective leaves the band on both sides): {}.\n**Bounded on one side only** (a ridge on the other): below {}; above {}.\n**Not identified** (the whole range within the band): {}.",
        names(Verdict::Identified),
        names(Verdict::BoundedBelow),
        names(Verdict::BoundedAbove),
        names(Verdict::NotIdentified)
    );
    if let Some(c) = compare {
        let (inside, outside): (Vec<_>, Vec<_>) =
            p.keys.iter().filter(|k| k.compare.is_some()).partition(|k| k.compare.is_some_and(|c| c.1));
        let list = |v: &[&crate::experiment::KeyProfile]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.iter().map(|k| format!("`{}`", k.key)).collect::<Vec<_>>().join(", ")
            }
        };
        let _ = writeln!(
            s,
            "\n**{c}** lies within this profile's band on {} of {} keys; outside on {}.",
            inside.len(),
            p.keys.len(),
            list(&outside)
        );
    }
    s.push_str("\n![profiles](profiles.svg)\n\n## Each profile\n\n");
    for k in &p.keys {
        let _ = writeln!(
            s,
            "`{}`:\n\n| value | LDI | FR1 | FR2 | distance | routes | J |\n|---:|---:|---:|---:|---:|---:|---:|",
            k.key
        );
        for q in &k.points {
            let m = &q.measured;
            let _ = writeln!(
                s,
                "| {} | {:.1} | {:.1} | {:.1} | {} | {} | {:.3} |",
                num(q.value),
                m.ldi,
                m.failure_rate_1,
                m.failure_rate_2,
                opt(m.distance_cm),
                reached(m),
                q.objective
            );
        }
        s.push('\n');
    }
    s
}

/// `sfsl profile`'s files: profile.md, profile.json and (with figures) profiles.svg.
pub fn profile_files(
    p: &crate::experiment::Profile,
    space: &Space,
    command: &str,
    centre: &str,
    compare: Option<&str>,
    dir: &std::path::Path,
) -> Result<Vec<(String, Vec<u8>)>, super::ReportError> {
    let mut files = vec![
        ("profile.md".to_string(), profile_markdown(p, command, centre, compare).into_bytes()),
        ("profile.json".to_string(), super::output::json_bytes(&dir.join("profile.json"), p)?),
    ];
    #[cfg(feature = "figures")]
    files.push(("profiles.svg".to_string(), super::figures::profiles(p, space)?.into_bytes()));
    #[cfg(not(feature = "figures"))]
    let _ = space;
    Ok(files)
}
