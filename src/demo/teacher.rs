//! A person at the workbench's keys, as a model (`docs/model.md`, "Demonstration
//! sources"): what a newcomer's recording looks like, made without a person, so that a
//! method's robustness to a poor teacher can be tuned and tested on generated sources.
//! Here too, the one entry to every teacher ([`drive_teacher`]: the scripted ones are
//! `supervisor.rs`'s) and `sfsl demo`'s stamped writer ([`write_demo`]).
//!
//! The model presses the keys teleop has: ↑ drives straight on (1 cm, 0°), ← and → turn
//! by the turn size and drive on (`[` `]` choose the size), ↓ backs up 1 cm (not a
//! recorded row); the robot slides along what it touches ([`Env::sliding`]) and is never
//! recovered for it (a person backs up by hand). Each press in front of the sensors is a
//! row of the recording, as teleop writes it. A style sets how the person drives:
//! - the turn size they use;
//! - their reaction: presses of ↑ after an obstacle comes into range, before they steer;
//! - how often they press ↑ in front of an obstacle anyway (straight on);
//! - which side they turn to: the open one, a random one per encounter, always left;
//! - beside an obstacle with the goal ahead, whether they drive straight past it;
//! - how close to the goal's direction they drive straight on in free space.

use rand::Rng;
use std::path::Path;
use std::sync::Arc;

use super::file::{DemoRow, DemoWriter, MAX_DEMO_ROWS};
use super::supervisor::DemoSummary;
use crate::config::{Config, Teacher};
use crate::control::behaviour::Behaviour;
use crate::error::{Error, InputError};
use crate::seeds::{rng_for, stream};
use crate::sim::Arena;
use crate::task::{Env, Episode, Observation};

/// Which way a person turns in front of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SideHabit {
    /// The side that reads less (the goal's side when both read alike), kept for the
    /// encounter.
    Open,
    /// A side at random, kept for the encounter.
    Random,
    /// Always left.
    Left,
}

/// How a person drives the keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// The teacher it models.
    pub teacher: Teacher,
    /// The turn of ← and → (degrees; one of teleop's `[` `]` sizes).
    pub turn_deg: f64,
    /// Presses of ↑ after an obstacle comes into range before steering: at least, at most.
    pub reaction: (u32, u32),
    /// The chance of pressing ↑ in front of an obstacle (after reacting).
    pub straight_rate: f64,
    /// Which side they turn to in front of an obstacle.
    pub side: SideHabit,
    /// Beside an obstacle with the goal within this angle ahead, they drive straight past
    /// (degrees; 0: they steer away).
    pub past_side_deg: f64,
    /// In free space they press ↑ while the goal is within this angle (degrees).
    pub goal_slack_deg: f64,
}

impl Style {
    /// The style of a person-like teacher; None for the scripted ones.
    pub fn of(t: Teacher) -> Option<Style> {
        let s = |turn_deg, reaction, straight_rate, side, past_side_deg, goal_slack_deg| Style {
            teacher: t,
            turn_deg,
            reaction,
            straight_rate,
            side,
            past_side_deg,
            goal_slack_deg,
        };
        match t {
            Teacher::Script | Teacher::Consistent => None,
            // Steps with single presses, looks, turns early to the open side at 15°, drives
            // past side obstacles toward a goal ahead (as the careful recording of a
            // scripted screen reader did: 136 of its 250 pairs drove straight past).
            Teacher::Careful => Some(s(15.0, (0, 1), 0.05, SideHabit::Open, 45.0, 10.0)),
            // Holds the keys: reacts three to six presses late, one 45° turn size, a side
            // at random, straight on a fifth of the time.
            Teacher::Hasty => Some(s(45.0, (3, 6), 0.2, SideHabit::Random, 60.0, 20.0)),
            // Mostly straight on in front of obstacles (a newcomer's recordings: "mostly
            // straight on in front of obstacles"), turning only now and then.
            Teacher::Straight => Some(s(15.0, (1, 3), 0.6, SideHabit::Random, 90.0, 15.0)),
            // Always turns left, 30° presses.
            Teacher::OneSided => Some(s(30.0, (1, 2), 0.1, SideHabit::Left, 30.0, 15.0)),
        }
    }
}

/// What a person remembers between presses.
#[derive(Debug, Clone, Default)]
struct Memory {
    /// The side of this encounter: -1 left, +1 right (controller sign).
    side: Option<f64>,
    /// Presses since an obstacle came into range (for the reaction).
    seen: u32,
    /// The reaction drawn for this encounter.
    reaction: u32,
    /// Presses of ↓ still to make after being blocked.
    backing: u32,
}

/// The key a person presses: its rotation (0 for ↑), or ↓ (None).
fn press<R: Rng + ?Sized>(st: &Style, m: &mut Memory, obs: &Observation, cfg: &Config, rng: &mut R) -> Option<f64> {
    if m.backing > 0 {
        m.backing -= 1;
        return None;
    }
    let th = cfg.sensors.detect_threshold;
    let g = &obs.groups;
    let toward_goal = |slack: f64| {
        if obs.theta_deg > slack {
            st.turn_deg
        } else if obs.theta_deg < -slack {
            -st.turn_deg
        } else {
            0.0
        }
    };
    if obs.behaviour == Behaviour::Seek {
        *m = Memory::default();
        return Some(toward_goal(st.goal_slack_deg));
    }
    if m.seen == 0 {
        m.reaction = rng.random_range(st.reaction.0..=st.reaction.1);
    }
    m.seen += 1;
    if m.seen <= m.reaction {
        // Not reacted yet: still pressing what they pressed in free space.
        return Some(toward_goal(st.goal_slack_deg));
    }
    if g.front >= th {
        if rng.random::<f64>() < st.straight_rate {
            return Some(0.0);
        }
        let side = *m.side.get_or_insert_with(|| match st.side {
            SideHabit::Left => -1.0,
            SideHabit::Random => {
                if rng.random::<bool>() {
                    1.0
                } else {
                    -1.0
                }
            }
            // Right reads more: turn left (negative), and the other way; alike: the goal's side.
            SideHabit::Open if (g.right - g.left).abs() > 50.0 => {
                if g.right > g.left {
                    -1.0
                } else {
                    1.0
                }
            }
            SideHabit::Open => {
                if obs.theta_deg >= 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
        });
        return Some(side * st.turn_deg);
    }
    // Beside an obstacle only: past it toward a goal ahead, or away from it.
    if obs.theta_deg.abs() <= st.past_side_deg {
        return Some(toward_goal(st.goal_slack_deg));
    }
    let away = if g.right >= g.left { -1.0 } else { 1.0 };
    Some(away * st.turn_deg)
}

/// Drives the person-like teacher `teacher` in `arena` until `samples` avoid rows are
/// recorded, every row through `sink` (as teleop writes them). Deterministic given the
/// seed (its own `[SUPERVISOR, DRIVE, 2]` stream).
pub fn drive(
    arena: Arc<Arena>,
    cfg: &Config,
    teacher: Teacher,
    samples: usize,
    seed: u64,
    mut sink: impl FnMut(&DemoRow) -> Result<(), Error>,
) -> Result<DemoSummary, Error> {
    let Some(st) = Style::of(teacher) else {
        return Err(InputError::invalid(
            "--teacher".as_ref(),
            format!("`{}` is a scripted supervisor, not a person-like teacher", teacher.name()),
        )
        .into());
    };
    let mut rng = rng_for(seed, &[stream::SUPERVISOR, stream::DRIVE, 2]);
    let no_room = |_| {
        InputError::invalid(
            &arena.source,
            format!(
                "the {} teacher (seed {seed}) stopped: no start and goal {} cm apart could be drawn",
                teacher.name(),
                cfg.protocol.min_start_goal_cm
            ),
        )
    };
    let mut env = Env::new(arena.clone(), cfg).sliding();
    env.check_room()?;
    env.reset(Episode::Sampled { face_goal: true }, &mut rng).map_err(no_room)?;
    let mut m = Memory::default();
    let mut sum = DemoSummary { rows: 0, avoid_rows: 0, goals: 0, failures: 0 };
    let mut presses = 0usize;
    while sum.avoid_rows < samples {
        // A person who never gets anywhere gives up as the scripted one does.
        if sum.rows >= MAX_DEMO_ROWS || presses >= 4 * MAX_DEMO_ROWS {
            return Err(InputError::invalid(
                &arena.source,
                format!(
                    "the {} teacher collected only {} of the {samples} pairs (avoid rows) in {} rows",
                    teacher.name(),
                    sum.avoid_rows,
                    sum.rows
                ),
            )
            .into());
        }
        presses += 1;
        let obs = *env.observation();
        let Some(cmd) = press(&st, &mut m, &obs, cfg, &mut rng) else {
            env.back_up(1.0);
            env.observe(&mut rng);
            continue;
        };
        sink(&DemoRow::new(sum.rows, env.world().pose(), &obs, cmd))?;
        sum.rows += 1;
        if obs.behaviour == Behaviour::Avoid {
            sum.avoid_rows += 1;
        }
        let t = env.step(cmd, &mut rng);
        if t.failure {
            sum.failures += 1;
        }
        // Blocked (it barely moved): back up two or three presses, then steer again.
        if t.contact && t.moved_cm < 0.5 {
            m.backing = rng.random_range(2..=3);
        }
        if t.reached {
            sum.goals += 1;
            env.next_leg(&mut rng).map_err(no_room)?;
        } else if t.truncated {
            // Teleop has no step limit: a person just goes on toward a new goal.
            env.next_leg(&mut rng).map_err(no_room)?;
        }
    }
    Ok(sum)
}

/// Drives the configuration's teacher (`supervisor.teacher`: the scripted supervisor, the
/// consistent one, or a person-like model, [`super::Style`]) in `arena` until `samples`
/// avoid rows are recorded, every row through `sink`.
pub fn drive_teacher(
    arena: Arc<Arena>,
    cfg: &Config,
    samples: usize,
    seed: u64,
    sink: impl FnMut(&DemoRow) -> Result<(), Error>,
) -> Result<DemoSummary, Error> {
    let t = cfg.supervisor.teacher;
    if t.person_like() {
        drive(arena, cfg, t, samples, seed, sink)
    } else {
        super::supervisor::drive(arena, cfg, samples, seed, sink)
    }
}

/// `sfsl demo`: drives and writes a demonstration file, through a temporary file renamed
/// into place at the end (a failed run leaves `out` as it was). An existing `out` is
/// refused unless `force`. A bad arena is bad input; a file that cannot be written is not.
pub fn write_demo(
    arena: Arc<Arena>,
    cfg: &Config,
    samples: usize,
    seed: u64,
    out: &Path,
    force: bool,
) -> Result<DemoSummary, Error> {
    Env::new(arena.clone(), cfg).check_room()?;
    let stamp = super::file::Stamp::new(cfg, &arena.name, cfg.supervisor.teacher.name())
        .map_err(|e| InputError::invalid("--config".as_ref(), e.0))?;
    let mut w = DemoWriter::replace(out, force, Some(&stamp))?;
    let summary = drive_teacher(arena, cfg, samples, seed, |row| w.write(row))?;
    w.finish()?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn rows(teacher: Teacher, seed: u64, n: usize) -> (Vec<DemoRow>, DemoSummary) {
        let cfg = Config::default();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let arena = Arc::new(Arena::load(&root.join("arenas/training.toml"), cfg.robot.radius_cm).unwrap());
        let mut v = Vec::new();
        let s = drive(arena, &cfg, teacher, n, seed, |r| {
            v.push(*r);
            Ok(())
        })
        .unwrap();
        (v, s)
    }

    #[test]
    fn a_person_like_drive_is_fixed_by_its_seed_and_presses_teleops_keys() {
        for t in [Teacher::Careful, Teacher::Hasty, Teacher::Straight, Teacher::OneSided] {
            let (a, sa) = rows(t, 4, 120);
            let (b, _) = rows(t, 4, 120);
            assert_eq!(a, b, "{t:?}: the same seed, the same rows");
            let (c, _) = rows(t, 5, 120);
            assert_ne!(a, c, "{t:?}: another seed, another drive");
            assert_eq!(sa.avoid_rows, 120);
            assert_eq!(a.iter().filter(|r| r.mode == Behaviour::Avoid).count(), 120);
            // Every command is a key of teleop: ↑ (0°) or the style's turn.
            let turn = Style::of(t).unwrap().turn_deg;
            assert!(a.iter().all(|r| r.action_deg == 0.0 || r.action_deg.abs() == turn), "{t:?}");
        }
    }

    #[test]
    fn the_styles_differ_as_documented() {
        let share = |t: Teacher, pred: &dyn Fn(&DemoRow) -> bool| {
            let (v, _) = rows(t, 1, 300);
            let front: Vec<&DemoRow> =
                v.iter().filter(|r| r.mode == Behaviour::Avoid && r.groups.front >= 100.0).collect();
            front.iter().filter(|r| pred(r)).count() as f64 / front.len().max(1) as f64
        };
        let straight = |r: &DemoRow| r.action_deg == 0.0;
        // In front of obstacles: the straight-on teacher presses ↑ most, the careful least.
        let (careful, straight_on) = (share(Teacher::Careful, &straight), share(Teacher::Straight, &straight));
        assert!(straight_on > 0.4 && careful < straight_on / 2.0, "careful {careful}, straight {straight_on}");
        // The one-sided teacher turns left in front of an obstacle: right only toward a
        // goal in its reaction time, where the hasty one turns right half the time.
        let right = |r: &DemoRow| r.action_deg > 0.0;
        let (one, hasty) = (share(Teacher::OneSided, &right), share(Teacher::Hasty, &right));
        assert!(one < 0.05 && hasty > 0.2, "one-sided {one}, hasty {hasty}");
        // The hasty one turns by 45° only.
        let (h, _) = rows(Teacher::Hasty, 1, 100);
        assert!(h.iter().any(|r| r.action_deg.abs() == 45.0));
    }

    #[test]
    fn the_scripted_teachers_are_no_person() {
        let cfg = Config::default();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let arena = Arc::new(Arena::load(&root.join("arenas/training.toml"), cfg.robot.radius_cm).unwrap());
        let e = drive(arena, &cfg, Teacher::Script, 10, 1, |_| Ok(())).unwrap_err();
        assert!(e.to_string().contains("not a person-like teacher"), "{e}");
    }
}
