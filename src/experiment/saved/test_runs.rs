//! A controller's greedy test (`sfsl test`): the batch's test phase with the file's own
//! settings, so the file's seed gives the batch's numbers for its run.

use std::sync::Arc;

use super::SavedController;
use crate::agent::{Agent, test_agent};
use crate::config::Config;
use crate::experiment::protocol::{RouteResult, run_tests};
use crate::sim::Arena;

impl SavedController {
    /// The test-phase controller (greedy, not learning) with the file's own settings.
    pub fn test_agent(&self) -> Box<dyn Agent> {
        test_agent(&self.consequents(), self.controller.controller())
    }

    /// The greedy test of this controller on every route of `tests`, once per seed of
    /// `seeds` (in parallel, results in `seeds`' order): the batch's test phase, so the
    /// file's own seed gives the batch's numbers for its run. Paths are not kept.
    pub fn test_runs(&self, tests: &[Arc<Arena>], cfg: &Config, seeds: &[u64]) -> Vec<Vec<RouteResult>> {
        use rayon::prelude::*;
        let cfg = self.controller.apply(cfg);
        seeds
            .par_iter()
            .map(|&seed| {
                let mut routes = run_tests(tests, &cfg, self.test_agent().as_ref(), seed);
                for r in &mut routes {
                    r.path = Vec::new();
                }
                routes
            })
            .collect()
    }
}
