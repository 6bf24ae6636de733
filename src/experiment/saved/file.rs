//! The controller file itself: its text (a rule's 13 worths to a line), the atomic
//! write, and the reading that checks everything (the schema version, the method, the
//! shapes, finite values, a consistent resume state) against the file's own settings.

use std::path::Path;

use super::{History, SCHEMA, SavedController, Settings};
use crate::config::Config;
use crate::control::fuzzy::N_RULES;
use crate::error::{Error, InputError, ValueError};
use crate::files::{read_text_limited, write_atomic};
use crate::learn::fsl::N_CAND;

impl SavedController {
    /// The file's text, a rule's 13 worths to a line.
    pub fn to_toml(&self) -> Result<String, ValueError> {
        let text = crate::config::toml_text(self)?;
        let mut out = String::with_capacity(text.len() + 256);
        for line in text.lines() {
            let grid_key = ["worths = [[", "start_worths = [[", "points = [["].iter().any(|k| line.starts_with(k));
            if grid_key && line.ends_with("]]") {
                // The serializer writes the grid on one line of numbers: one row a line.
                let (key, grid) = line.split_once(" = ").unwrap_or((line, ""));
                let inner = &grid[1..grid.len() - 1];
                out.push_str(key);
                out.push_str(" = [\n    ");
                out.push_str(&inner.replace("], [", "],\n    ["));
                out.push_str(",\n]\n");
            } else {
                out.push_str(line);
                out.push('\n');
            }
        }
        Ok(out)
    }

    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        let text = self.to_toml().map_err(|e| Error::io(path, "write", std::io::Error::other(e)))?;
        write_atomic(path, text.as_bytes())
    }

    /// Reads and checks a controller file.
    pub fn load(path: &Path) -> Result<SavedController, InputError> {
        let text = read_text_limited(path)?;
        Self::parse(path, &text)
    }

    /// Parses and checks controller text; `path` names it in messages.
    pub fn parse(path: &Path, text: &str) -> Result<SavedController, InputError> {
        let s: SavedController = toml::from_str(text).map_err(|e| InputError::toml(path, text, &e))?;
        s.check().map_err(|m| m.at(path))?;
        Ok(s)
    }

    /// The checks of [`SavedController::parse`].
    pub fn check(&self) -> Result<(), ValueError> {
        if self.schema != SCHEMA {
            return Err(format!("schema {} is not the version this sfsl reads ({SCHEMA})", self.schema).into());
        }
        self.method_of()?;
        for (what, h) in [("config_hash", &self.config_hash), ("train_arena.hash", &self.train_arena.hash)] {
            if h.len() != 16 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(format!("{what}: `{}` is not 16 hexadecimal digits", crate::error::shown(h)).into());
            }
        }
        match (&self.worths, &self.consequents) {
            (Some(w), None) => grid(w, "worths")?,
            (None, Some(q)) => {
                if q.len() != N_RULES || !q.iter().all(|&v| is_worth(v)) {
                    return Err(format!("consequents: {N_RULES} finite numbers are needed, found {}", q.len()).into());
                }
            }
            _ => return Err("a controller holds either worths (24 x 13) or consequents (24), not both".into()),
        }
        if let Some(w) = &self.start_worths {
            grid(w, "start_worths")?;
        }
        if let Some(d) = &self.demonstrations {
            // A demonstration file holds at most 500,000 rows; each counts once per rule.
            let most = crate::demo::MAX_DEMO_ROWS as u64;
            if d.pairs > most {
                return Err(format!("demonstrations.pairs: {} is more than the {most} a file may hold", d.pairs).into());
            }
            counts_grid(&d.counts, "demonstrations.counts", d.pairs)?;
        }
        if let Some(t) = &self.tries {
            // A candidate changes at most once a learning step.
            counts_grid(t, "tries", self.learning_steps)?;
        }
        if let Some(h) = &self.history {
            self.check_history(h)?;
        }
        let c = &self.controller;
        // The controller's own settings, checked on their own: a base whose other keys
        // agree with them (a file saved under `[reward] failure_n = 1500, near_n = 1000`
        // is valid though the default near_n is 2000).
        let mut base = Config::default();
        base.reward.near_n = base.reward.near_n.min(c.failure_n);
        let probe = Settings::apply(c, &base);
        probe.validate().map_err(|e| format!("controller: {e}"))?;
        // What a run can have done: at most the largest protocol.max_episodes (1e5), each
        // of at most the largest protocol.max_steps (1e6) learning steps.
        if self.episodes > 100_000 {
            return Err(format!("episodes: {} is more than the 100000 a run may have", self.episodes).into());
        }
        // The episodes learned and the one in progress (a file saved mid-episode).
        if self.learning_steps > (u64::from(self.episodes) + 1) * 1_000_000 {
            return Err(format!(
                "learning_steps: {} is more than {} episodes of at most 1000000 steps can hold",
                self.learning_steps,
                self.episodes + 1
            )
            .into());
        }
        if self.ldi.is_some_and(|l| l > self.episodes) {
            return Err(format!("ldi: more than the {} episodes learned", self.episodes).into());
        }
        if let Some(r) = &self.resume {
            // Saved between episodes, the steps are the episodes'; saved mid-episode, the
            // one in progress adds at most a million more.
            let steps: u64 =
                r.episode_steps.iter().map(|&s| u64::from(s)).sum::<u64>() + if r.at_boundary { 0 } else { 1_000_000 };
            if self.learning_steps > steps {
                return Err(format!(
                    "learning_steps: {} is more than the {steps} steps of the episodes in [resume]",
                    self.learning_steps
                )
                .into());
            }
            let n = r.episode_steps.len();
            if r.episode_failures.len() != n || r.episode_reached.len() != n || n != self.episodes as usize {
                return Err(
                    format!("resume: the episode series must all have the {} episodes learned", self.episodes).into()
                );
            }
            if r.rng_word_pos.parse::<u128>().is_err() {
                return Err(format!("resume.rng_word_pos: `{}` is not a whole number", r.rng_word_pos).into());
            }
            if u64::from(r.total_failures) != r.episode_failures.iter().map(|&f| u64::from(f)).sum::<u64>() {
                return Err("resume.total_failures: not the sum of the episodes' failures".into());
            }
            if r.early_failures > r.total_failures {
                return Err("resume.early_failures: more than resume.total_failures".into());
            }
            if r.streak as usize > n {
                return Err(format!("resume.streak: {} is more than the {n} episodes", r.streak).into());
            }
        }
        Ok(())
    }
}

impl SavedController {
    /// `[history]` fits the run: increasing steps within its learning steps, one row of
    /// 13 finite worths a step for each rule kept, rules and episodes that exist.
    fn check_history(&self, h: &History) -> Result<(), ValueError> {
        let steps = self.learning_steps;
        if h.steps.len() > HISTORY_MOST {
            return Err(format!(
                "history.steps: {} points, more than the {HISTORY_MOST} a file may keep",
                h.steps.len()
            )
            .into());
        }
        // An episode that never met an obstacle learns nothing: two ends can share a step.
        for (what, s, strict) in [("history.steps", &h.steps, true), ("history.episode_ends", &h.episode_ends, false)] {
            if s.windows(2).any(|p| p[0] > p[1] || (strict && p[0] == p[1])) {
                let how = if strict { "increase" } else { "never go back" };
                return Err(format!("{what}: the learning steps must {how}").into());
            }
            if let Some(t) = s.iter().find(|&&t| t > steps) {
                return Err(format!("{what}: step {t} is past the file's {steps} learning steps").into());
            }
        }
        if h.episode_ends.len() > self.episodes as usize {
            return Err(format!(
                "history.episode_ends: {} ends, more than the {} episodes learned",
                h.episode_ends.len(),
                self.episodes
            )
            .into());
        }
        if h.leads.len() > HISTORY_MOST {
            return Err(format!(
                "history.leads: {} changes, more than the {HISTORY_MOST} a file may keep",
                h.leads.len()
            )
            .into());
        }
        let mut seen = [false; N_RULES];
        for r in &h.rules {
            let Some(i) = rule_index(r.rule) else {
                return Err(format!("history.rule: rule {} is not one of 1 to {N_RULES}", r.rule).into());
            };
            if std::mem::replace(&mut seen[i], true) {
                return Err(format!("history.rule: rule {} is there twice", r.rule).into());
            }
            if r.points.len() != h.steps.len() || r.points.iter().any(|p| p.len() != N_CAND) {
                return Err(format!(
                    "history.rule {}: one row of {N_CAND} worths for each of the {} steps is needed",
                    r.rule,
                    h.steps.len()
                )
                .into());
            }
            if !r.points.iter().flatten().all(|&v| is_worth(f64::from(v))) {
                return Err(format!("history.rule {}: every worth must be a finite number within 1e12", r.rule).into());
            }
        }
        for l in &h.leads {
            if rule_index(l.rule).is_none() {
                return Err(format!("history.leads: rule {} is not one of 1 to {N_RULES}", l.rule).into());
            }
            if l.learning_step > steps || l.episode == 0 || l.episode > self.episodes + 1 {
                return Err(format!(
                    "history.leads: a lead change at episode {}, learning step {}, is not in this run",
                    l.episode, l.learning_step
                )
                .into());
            }
        }
        Ok(())
    }
}

/// The most history points (and lead changes) a file may keep (it writes
/// [`super::HISTORY_SAVED`] points and at most 64 changes a rule).
const HISTORY_MOST: usize = 4096;

/// Rule `rule` (from 1) as an index, if it is one of the 24.
fn rule_index(rule: u32) -> Option<usize> {
    (rule as usize).checked_sub(1).filter(|&i| i < N_RULES)
}

/// A worth a file may hold: finite, within 1e12.
fn is_worth(v: f64) -> bool {
    v.is_finite() && v.abs() <= 1e12
}

/// 24 rows of 13 counts, each row adding up to at most `most`: a rule is counted at most
/// once a pair (Fig. 5 gives each of a pair's strongest rules one count) and tries one
/// candidate a learning step (a file whose every count equalled its pairs, 312 times
/// the pairs in all, was once accepted).
fn counts_grid(c: &[Vec<u32>], what: &str, most: u64) -> Result<(), ValueError> {
    if c.len() != N_RULES || c.iter().any(|r| r.len() != N_CAND) {
        return Err(format!("{what}: {N_RULES} rows of {N_CAND} counts are needed").into());
    }
    if let Some(v) = c.iter().flatten().find(|&&v| u64::from(v) > most) {
        return Err(format!("{what}: a count of {v} is more than the {most} possible").into());
    }
    if let Some((i, sum)) =
        c.iter().map(|r| r.iter().map(|&v| u64::from(v)).sum::<u64>()).enumerate().find(|&(_, sum)| sum > most)
    {
        return Err(format!("{what}: rule {}'s counts add up to {sum}, more than the {most} possible", i + 1).into());
    }
    Ok(())
}

fn grid(w: &[Vec<f64>], what: &str) -> Result<(), ValueError> {
    if w.len() != N_RULES || w.iter().any(|r| r.len() != N_CAND) {
        return Err(format!("{what}: {N_RULES} rows of {N_CAND} worths are needed").into());
    }
    if !w.iter().flatten().all(|&v| is_worth(v)) {
        return Err(format!("{what}: every worth must be a finite number within 1e12").into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::training;
    use super::*;
    use crate::agent::{Consequents, Method};
    use crate::experiment::{Learning, initial_agent};
    use crate::learn::Supervision;
    use crate::learn::fsl::Worths;

    #[test]
    fn a_controller_file_round_trips() {
        let cfg = Config::default();
        let arena = training();
        let agent = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 3);
        let mut l = Learning::new(arena.clone(), &cfg, agent, 3);
        for _ in 0..3000 {
            l.step();
        }
        let s = SavedController::new(Method::FSL, l.agent(), Some(&Worths::default()), Some(&l), &cfg, &arena, 3)
            .unwrap()
            .unwrap();
        let text = s.to_toml().unwrap();
        let back = SavedController::parse(Path::new("c.toml"), &text).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.consequents(), Consequents::Worths(l.agent().worths().unwrap().clone()));
    }

    /// The demonstration counts and tries a file keeps round-trip, and counts no run can
    /// have (a count past the pairs or the learning steps, a wrong shape) are refused.
    #[test]
    fn demonstrations_and_tries_round_trip_and_are_bounded() {
        let cfg = Config::default();
        let arena = training();
        let rows = crate::demo::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("demos/training.csv")).unwrap();
        let sup = crate::demo::supervision(&rows, &cfg);
        let mut l = Learning::new(arena.clone(), &cfg, initial_agent(Method::SFSL, &sup, &cfg, 2), 2);
        for _ in 0..500 {
            l.step();
        }
        let mut tries = vec![vec![0u32; N_CAND]; N_RULES];
        tries[22][4] = 7;
        let s = SavedController::new(Method::SFSL, l.agent(), None, Some(&l), &cfg, &arena, 2)
            .unwrap()
            .unwrap()
            .with_demonstrations(sup.pairs.len(), &sup.counts)
            .with_tries(tries.clone());
        let back = SavedController::parse(Path::new("c.toml"), &s.to_toml().unwrap()).unwrap();
        assert_eq!(back.counts(), Some(sup.counts.clone()));
        assert_eq!(back.demonstrations.as_ref().unwrap().pairs, sup.pairs.len() as u64);
        assert_eq!(back.tries, Some(tries));
        // A method that ignores demonstrations keeps none.
        let f = SavedController::new(Method::FSL, l.agent(), None, Some(&l), &cfg, &arena, 2)
            .unwrap()
            .unwrap()
            .with_demonstrations(sup.pairs.len(), &sup.counts);
        assert!(f.demonstrations.is_none());
        let refused = |edit: &dyn Fn(&mut SavedController), want: &str| {
            let mut bad = s.clone();
            edit(&mut bad);
            let e = SavedController::parse(Path::new("c.toml"), &bad.to_toml().unwrap()).expect_err(want).to_string();
            assert!(e.contains(want), "{e}");
        };
        refused(&|b| b.demonstrations.as_mut().unwrap().counts[3][0] = 5_000, "demonstrations.counts: a count of 5000");
        refused(
            &|b| {
                let d = b.demonstrations.as_mut().unwrap();
                let pairs = d.pairs as u32;
                d.counts.iter_mut().flatten().for_each(|c| *c = pairs);
            },
            "demonstrations.counts: rule 1's counts add up to",
        );
        refused(&|b| b.demonstrations.as_mut().unwrap().pairs = 600_000, "demonstrations.pairs: 600000");
        refused(&|b| b.demonstrations.as_mut().unwrap().counts.pop().map_or((), drop), "24 rows of 13 counts");
        refused(&|b| b.tries.as_mut().unwrap()[0][0] = u32::MAX, "tries: a count of 4294967295");
    }

    /// `[history]` round-trips (a rule's points one a line) and histories no run can have
    /// are refused by what is wrong.
    #[test]
    fn a_history_round_trips_and_must_fit_the_run() {
        let cfg = Config::default();
        let arena = training();
        let mut l =
            Learning::new(arena.clone(), &cfg, initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 4), 4);
        while l.records().len() < 2 {
            l.step();
        }
        let steps = l.agent().learning_steps();
        let h = crate::experiment::History {
            steps: vec![0, steps / 2, steps],
            episode_ends: vec![steps / 3, steps / 3],
            leads: vec![crate::experiment::Lead { rule: 23, learning_step: 5, episode: 1, step: 9, lost: true }],
            rules: vec![crate::experiment::RuleHistory { rule: 23, points: vec![vec![0.5; N_CAND]; 3] }],
        };
        let s = SavedController::new(Method::FSL, l.agent(), None, Some(&l), &cfg, &arena, 4)
            .unwrap()
            .unwrap()
            .with_history(h.clone());
        let text = s.to_toml().unwrap();
        assert!(text.contains("[[history.rule]]\nrule = 23\npoints = [\n    [0.5, "), "{text}");
        let back = SavedController::parse(Path::new("c.toml"), &text).unwrap();
        assert_eq!(back.history, Some(h));
        let refused = |edit: &dyn Fn(&mut crate::experiment::History), want: &str| {
            let mut bad = s.clone();
            edit(bad.history.as_mut().unwrap());
            let e = SavedController::parse(Path::new("c.toml"), &bad.to_toml().unwrap()).expect_err(want).to_string();
            assert!(e.contains(want), "{e}");
        };
        refused(&|h| h.steps.swap(0, 1), "history.steps: the learning steps must increase");
        refused(&|h| h.steps[2] = steps + 1, &format!("step {} is past the file's {steps} learning steps", steps + 1));
        refused(&|h| h.episode_ends = vec![9, 3], "history.episode_ends: the learning steps must never go back");
        refused(&|h| h.episode_ends = vec![1, 2, 3], "3 ends, more than the 2 episodes learned");
        refused(&|h| h.rules[0].rule = 0, "history.rule: rule 0 is not one of 1 to 24");
        refused(&|h| h.rules.push(h.rules[0].clone()), "history.rule: rule 23 is there twice");
        refused(
            &|h| h.rules[0].points.pop().map_or((), drop),
            "history.rule 23: one row of 13 worths for each of the 3",
        );
        refused(&|h| h.rules[0].points[1][4] = f32::INFINITY, "history.rule 23: every worth must be a finite number");
        refused(&|h| h.leads[0].rule = 25, "history.leads: rule 25 is not one of 1 to 24");
        refused(&|h| h.leads[0].episode = 4, "a lead change at episode 4, learning step 5, is not in this run");
        refused(&|h| h.leads = vec![h.leads[0]; 4097], "history.leads: 4097 changes, more than the 4096");
    }

    #[test]
    fn bad_files_are_refused_by_name() {
        let cfg = Config::default();
        let arena = training();
        let agent = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 1);
        let good = SavedController::new(Method::FSL, agent.as_ref(), None, None, &cfg, &arena, 1)
            .unwrap()
            .unwrap()
            .to_toml()
            .unwrap();
        let p = Path::new("bad.toml");
        for (text, what) in [
            (good.replace("schema = 1", "schema = 2"), "schema 2"),
            (good.replace("method = \"fsl\"", "method = \"dqn\""), "unknown method"),
            (good.replacen("0.0, ", "nan, ", 1), "finite"),
            (good.replacen("[0.0, ", "[", 1), "24 rows of 13"),
            (good[..good.len() / 2].to_string(), "bad.toml:"),
            (good.replace("near_full = 0.25", "near_full = 7.0"), "fuzzy.near_full"),
            (format!("{good}\nextra = 1\n"), "unknown field"),
        ] {
            let e = SavedController::parse(p, &text).unwrap_err();
            let m = e.to_string();
            assert!(m.starts_with("bad.toml") && (m.contains(what) || e.message.contains(what)), "{what}: {m}");
        }
    }
}
