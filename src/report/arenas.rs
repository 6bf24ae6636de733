//! What the passage check of the arenas ([`crate::sim::passages`]) becomes on the command
//! line: the report of `sfsl arena check` and the warnings of `--batch`, `sweep` and
//! `calibrate`.

use std::sync::Arc;

use std::fmt::Write as _;

use crate::config::Config;
use crate::experiment::Inputs;
use crate::sim::passages::{Check, Class, Passage, check, open_min_cm};
use crate::sim::route_length::route_lengths;
use crate::sim::{Arena, Solid};

/// `sfsl arena check`: each arena's passage report under its label, and the labels of
/// those with a narrow passage they do not declare.
pub fn arena_check(labels: &[String], arenas: &[Arc<Arena>], cfg: &Config) -> (String, Vec<String>) {
    let mut text = String::new();
    let mut failed = Vec::new();
    for (label, a) in labels.iter().zip(arenas) {
        let c = check(a, cfg.robot.radius_cm);
        text += &check_text(&c, label, a);
        text += &route_text(a, cfg);
        if !c.passes() {
            failed.push(label.clone());
        }
    }
    (text, failed)
}

/// The report of `sfsl arena check` of `c` for the arena labelled `label`.
pub fn check_text(c: &Check, label: &str, arena: &Arena) -> String {
    let (boxes, cyl) = arena.solids.iter().fold((0, 0), |(b, c), s| match s {
        Solid::Rect { .. } => (b + 1, c),
        Solid::Disk { .. } => (b, c + 1),
    });
    let n = |k: usize, one: &str, many: &str| format!("{k} {}", if k == 1 { one } else { many });
    let mut t = format!(
        "{label} ({}, {} x {} cm, {}, {}, {})\n",
        arena.name,
        arena.width,
        arena.height,
        n(boxes, "box", "boxes"),
        n(cyl, "cylinder", "cylinders"),
        n(arena.routes.len(), "route", "routes")
    );
    let (closed, open) = (2.0 * c.robot_radius, open_min_cm(c.robot_radius));
    t += &format!(
        "  free area for the robot's centre: {:.0} cm² ({:.1}% of the arena)\n",
        c.free_area_cm2,
        100.0 * c.free_fraction
    );
    match c.narrowest_open() {
        Some(p) => t += &format!("  narrowest open passage: {p}\n"),
        None => t += "  narrowest open passage: none\n",
    }
    let closed_n = c.passages.iter().filter(|p| p.class == Class::Closed && p.width_cm > 0.0).count();
    t += &format!("  closed gaps (narrower than the robot's {closed} cm, above 0): {closed_n}\n");
    let narrow: Vec<&Passage> = c.narrow().collect();
    if narrow.is_empty() {
        t += &format!("  passages between {closed} and {open} cm: none\n  ok\n");
    } else {
        t += &format!("  passages between {closed} and {open} cm: {}\n", narrow.len());
        for p in &narrow {
            t += &format!("    {p}\n");
        }
        if c.deliberate {
            t += "  ok: the arena says its narrow passages are deliberate\n";
        } else {
            t += "  NARROW: a robot fits but has about 2 cm to spare; widen or close these, \
                   or set deliberate_narrow_passages = true\n";
        }
    }
    t
}

/// What an episode can cover: `max_steps` control steps of `step_cm` (cm), an upper bound
/// of the path (a step turns or goes forward by at most the step).
pub fn episode_reach_cm(cfg: &Config) -> f64 {
    f64::from(cfg.protocol.max_steps) * cfg.robot.step_cm
}

/// The routes' lines of `sfsl arena check`: each route's straight line and shortest clear
/// path ([`route_lengths`]) against what an episode covers at `cfg`'s step.
pub fn route_text(arena: &Arena, cfg: &Config) -> String {
    let reach = episode_reach_cm(cfg);
    let mut t = String::new();
    for (i, (r, l)) in
        arena.routes.iter().zip(route_lengths(arena, cfg.robot.radius_cm, cfg.protocol.goal_radius_cm)).enumerate()
    {
        let _ = write!(
            t,
            "  route {} ({:.1}, {:.1}) -> ({:.1}, {:.1}): {:.1} cm straight; ",
            i + 1,
            r.start[0],
            r.start[1],
            r.goal[0],
            r.goal[1],
            l.straight_cm
        );
        match l.path_cm {
            None => t += "no path 5 cm clear of every surface reaches the goal\n",
            Some(p) => {
                let room = reach / p;
                let verdict = if room < 1.0 {
                    "LONG: an episode cannot cover it"
                } else if room < ROOM_FOR_DETOURS {
                    "tight: little room for detours"
                } else {
                    "ok"
                };
                let _ = writeln!(
                    t,
                    "clear path to within {} cm {p:.1} cm; {} steps of {} cm cover {reach:.0} cm, {room:.2}x: {verdict}",
                    cfg.protocol.goal_radius_cm,
                    cfg.protocol.max_steps,
                    crate::stats::significant(cfg.robot.step_cm, 4)
                );
            }
        }
    }
    t
}

/// What an episode must cover of a route's shortest clear path for the route to leave room
/// for the detours of avoidance: twice it (the controllers' mean paths, where they reach,
/// are 1.1 to 2.1 times the shortest on the shipped, paper-length and paper-scale routes;
/// docs/arenas.md).
pub const ROOM_FOR_DETOURS: f64 = 2.0;

/// A warning for each test route of `inputs` an episode cannot cover at the run's step.
pub fn route_warnings(inputs: &Inputs) -> Vec<String> {
    let reach = episode_reach_cm(&inputs.cfg);
    let mut out = Vec::new();
    for (a, label) in inputs.tests.iter().zip(&inputs.labels.tests) {
        if a.solids.len() > MAX_WARNING_SHAPES {
            continue;
        }
        for (i, l) in
            route_lengths(a, inputs.cfg.robot.radius_cm, inputs.cfg.protocol.goal_radius_cm).iter().enumerate()
        {
            match l.path_cm {
                None => out.push(format!("warning: route {} of {label}: no path 5 cm clear of every surface reaches its goal", i + 1)),
                Some(p) if p > reach => out.push(format!(
                    "warning: route {} of {label} needs a {p:.0} cm path; {} steps of {} cm cover {reach:.0} cm: no run can reach it (see `sfsl arena check`)",
                    i + 1,
                    inputs.cfg.protocol.max_steps,
                    crate::stats::significant(inputs.cfg.robot.step_cm, 4)
                )),
                Some(_) => {}
            }
        }
    }
    out
}

/// One line for a warning on stderr of `c`, or None when the check passes.
pub fn passage_warning(c: &Check, label: &str) -> Option<String> {
    if c.passes() {
        return None;
    }
    let narrow: Vec<String> = c.narrow().map(|p| p.to_string()).collect();
    Some(format!(
        "warning: {label} has {} passage(s) between {} and {} cm, where the robot fits with about 2 cm \
         to spare and most failures happen: {} (see `sfsl arena check`)",
        narrow.len(),
        2.0 * c.robot_radius,
        open_min_cm(c.robot_radius),
        narrow.join("; ")
    ))
}

/// A warning when the demonstration file was recorded in another configuration than the
/// run's (its stamp's hash is not this configuration's): its readings are another
/// sensor's, its steps another robot's.
pub fn demo_warnings(inputs: &Inputs) -> Vec<String> {
    let Some(label) = &inputs.labels.demos else { return Vec::new() };
    let mut out = Vec::new();
    if let Some(stamp) = &inputs.demos_stamp
        && inputs.cfg.world_hash().ok().as_deref() != Some(stamp.config.as_str())
    {
        out.push(format!(
            "warning: {label} was recorded in another world (robot and sensors, hash {}{}) than this run's: its readings and steps are another model's",
            stamp.config,
            stamp.teacher.as_ref().map_or(String::new(), |t| format!(", by {t}"))
        ));
    }
    // How good the recording is as teaching, judged as the workbench judges it.
    if let Some((_, rows)) = &inputs.demos {
        let q = crate::demo::quality::Quality::of(rows, &inputs.cfg);
        out.extend(q.faults().into_iter().map(|(_, why)| format!("warning: {label} as teaching: {why}")));
    }
    out
}

/// The most shapes an arena may have for the batch and the sweep to check its passages
/// before running (the check of 800 tiny cylinders takes about 0.2 s).
pub const MAX_WARNING_SHAPES: usize = 1000;

/// A warning for each arena of `inputs` (training first, then the tests) with a passage
/// between the robot's diameter and 15 cm that it does not declare deliberate, and for
/// each test route an episode cannot cover (`route_warnings`).
pub fn arena_warnings(inputs: &Inputs) -> Vec<String> {
    let r = inputs.cfg.robot.radius_cm;
    std::iter::once((&inputs.train, &inputs.labels.train))
        .chain(inputs.tests.iter().zip(&inputs.labels.tests))
        .filter_map(|(a, label)| {
            // The warning must not cost more than the runs: past this many shapes the
            // check is left to `sfsl arena check`, and the note says so.
            if a.solids.len() > MAX_WARNING_SHAPES {
                return Some(format!(
                    "note: {label} has {} shapes; its passages are not checked here (more than {MAX_WARNING_SHAPES}): run `sfsl arena check {label}`",
                    a.solids.len()
                ));
            }
            passage_warning(&check(a, r), label)
        })
        .chain(route_warnings(inputs))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn a_narrow_passage_warns_unless_it_is_deliberate() {
        let bx = "[[box]]\ncenter_cm = [28.0, 60.0]\nsize_cm = [10.0, 16.0]\n";
        let arena =
            |body: &str| Arena::parse(Path::new("t.toml"), &format!("size_cm = [120.0, 80.0]\n{body}"), 3.5).unwrap();
        let w = passage_warning(&check(&arena(bx), 3.5), "t.toml").unwrap();
        assert!(w.contains("t.toml") && w.contains("12.0 cm between box 1 and the top wall"), "{w}");
        let deliberate = arena(&format!("deliberate_narrow_passages = true\n{bx}"));
        assert_eq!(passage_warning(&check(&deliberate, 3.5), "t.toml"), None);
        let text = check_text(&check(&arena(bx), 3.5), "t.toml", &arena(bx));
        assert!(text.contains("passages between 7 and 15 cm: 1") && text.contains("NARROW"), "{text}");
    }

    #[test]
    fn a_route_longer_than_an_episode_says_so() {
        let text = "size_cm = [120.0, 80.0]\n[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n";
        let a = Arena::parse(Path::new("t.toml"), text, 3.5).unwrap();
        let at = |step: f64| {
            let mut cfg = Config::default();
            cfg.robot.step_cm = step;
            route_text(&a, &cfg)
        };
        // 95 cm to the goal's circle: 300 cm covers 3.16 times it, 210 cm 2.2 times (room
        // for detours), 180 cm 1.9 times and 120 cm 1.26 times (tight), 90 cm not.
        assert!(
            at(1.0).contains("100.0 cm straight") && at(1.0).contains("300 cm, 3.1") && at(1.0).ends_with(": ok\n"),
            "{}",
            at(1.0)
        );
        assert!(at(0.7).ends_with(": ok\n"), "{}", at(0.7));
        for step in [0.6, 0.4] {
            assert!(at(step).contains("tight: little room for detours"), "{}", at(step));
        }
        assert!(at(0.3).contains("LONG: an episode cannot cover it"), "{}", at(0.3));
    }
}
