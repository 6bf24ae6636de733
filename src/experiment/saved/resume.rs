//! Going on from a controller file (`sfsl train --controller`): the learning run it
//! resumes, exactly when it was saved at an episode boundary.

use std::sync::Arc;

use super::SavedController;
use crate::config::Config;
use crate::error::ValueError;
use crate::experiment::protocol::{Checkpoint, EpisodeRecord, Learning};
use crate::sim::Arena;

impl SavedController {
    /// The learning run this file resumes: the same run seed, its episodes, the learning
    /// rate going on. Exact when the file was saved at an episode boundary.
    pub fn resume_learning(&self, train: Arc<Arena>, cfg: &Config) -> Result<Learning, ValueError> {
        let method = self.method_of()?;
        if !method.learns() {
            return Err(format!("{} does not learn", method.label()).into());
        }
        let cfg = self.controller.apply(cfg);
        let agent = method
            .resume(&self.consequents(), self.learning_steps, &cfg)
            .ok_or_else(|| format!("{} cannot go on from these consequents", method.label()))?;
        let r = self.resume.as_ref().ok_or("the file has no [resume] state")?;
        if self.episodes > cfg.protocol.max_episodes {
            return Err(format!(
                "the file has learned {} episodes, more than the {} the configuration allows (protocol.max_episodes)",
                self.episodes, cfg.protocol.max_episodes
            )
            .into());
        }
        let records = (0..r.episode_steps.len())
            .map(|k| EpisodeRecord {
                steps: r.episode_steps[k],
                failures: r.episode_failures[k],
                reached: r.episode_reached[k],
            })
            .collect();
        let checkpoint = Checkpoint {
            records,
            streak: r.streak,
            total_failures: r.total_failures,
            early_failures: r.early_failures,
            rng_word_pos: r.rng_word_pos.parse().map_err(|_| "resume.rng_word_pos is not a number")?,
            learning_steps: self.learning_steps,
            at_boundary: r.at_boundary,
        };
        Ok(Learning::resume(train, &cfg, agent, self.seed, &checkpoint))
    }
}

#[cfg(test)]
mod tests {
    use super::super::training;
    use super::*;
    use crate::agent::Method;
    use crate::experiment::initial_agent;
    use std::path::Path;

    #[test]
    fn resumed_learning_equals_learning_that_never_stopped() {
        let cfg = Config::default();
        let arena = training();
        for method in [Method::SFSL, "fsl-lambda".parse().unwrap(), "fql".parse().unwrap()] {
            let rows = crate::demo::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("demos/training.csv")).unwrap();
            let sup = crate::demo::supervision(&rows, &cfg);
            let mut a = Learning::new(arena.clone(), &cfg, initial_agent(method, &sup, &cfg, 5), 5);
            // Learn to an episode boundary, save, and go on both ways.
            while a.records().len() < 12 || a.env().episode().steps != 0 {
                a.step();
            }
            let saved = SavedController::new(method, a.agent(), None, Some(&a), &cfg, &arena, 5).unwrap().unwrap();
            let saved = SavedController::parse(Path::new("s.toml"), &saved.to_toml().unwrap()).unwrap();
            assert!(saved.resume.as_ref().unwrap().at_boundary);
            let mut b = saved.resume_learning(arena.clone(), &cfg).unwrap();
            assert_eq!(b.records(), a.records());
            for k in 0..20_000 {
                let (x, y) = (a.step(), b.step());
                assert_eq!(x, y, "{method} step {k} after resuming");
                if x.is_none() {
                    break;
                }
            }
            assert!(b.agent().learning_steps() > saved.learning_steps, "{method}: learning went on");
            assert_eq!(a.agent().worths(), b.agent().worths(), "{method}");
            assert_eq!(a.agent().learning_steps(), b.agent().learning_steps());
        }
    }
}
