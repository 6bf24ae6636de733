//! `sfsl sweep`: the batch over a grid of parameters, or over a design of a space.

use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;

use sfsl::agent::Method;
use sfsl::experiment::{MAX_DESIGN, Param, Space, SweepSpec, parse_param};
use sfsl::files::{IoPath, Role};
use sfsl::report::{self, SweepFile};

use super::args::{ExpArgs, parse_cell_range};
use super::{CliError, Invocation, Run, inputs, io, note, out, progress_bar};

/// `sfsl sweep`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// NAME=V1,V2,... (repeat for a grid): a configuration key, a short name
    /// (temperature, alpha0, gamma, tau, b, k, near_full, seek_max_turn, scaled_k) or demos.
    #[arg(long = "param", value_name = "NAME=VALUES", required_unless_present = "design", value_parser = parse_param)]
    params: Vec<Param>,
    #[command(flatten)]
    exp: ExpArgs,
    /// Runs per method and cell.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    runs: u32,
    /// Write sweep.md, sweep.json and a heat map per metric here.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Compute only cells A..B of the grid (0-based, end excluded, the first parameter
    /// varying slowest); `sfsl merge` joins the slices' directories.
    #[arg(long, value_name = "A..B", value_parser = parse_cell_range)]
    cell_range: Option<(u32, u32)>,
    /// A calibration space: with --design, its keys are swept; either way the cell
    /// nearest its target (by the calibration's objective on FSL's means) is named
    /// and written to DIR/best.toml.
    #[arg(long, value_name = "FILE")]
    space: Option<PathBuf>,
    /// N points of a scrambled Sobol design over --space's keys instead of a grid
    /// (seeded by --seed), e.g. a calibration's first look, sliced over a cluster; at most
    /// 65536 (the generator's sequence length).
    #[arg(long, value_name = "N", requires = "space", conflicts_with = "params", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_DESIGN)))]
    design: Option<u32>,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = self.exp.paths();
        v.extend(inputs("--space", &self.space));
        v.extend(self.out.iter().map(|p| io("--out", p, Role::OutDir)));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        if let Some(d) = &self.out {
            super::check_out_dir(d)?;
        }
        self.exp.check_seeds(self.runs)?;
        let methods = self.exp.methods_or(&[Method::SFSL, Method::FSL]);
        let inputs = self.exp.load(&methods)?;
        super::warn_arenas(&inputs);
        let space = self.space.as_deref().map(Space::load).transpose()?;
        let (params, design) = match (&space, self.design) {
            (Some(space), Some(n)) => {
                let (params, cells) = space.design_params(n, self.exp.seed);
                (params, Some(cells))
            }
            _ => (self.params, None),
        };
        let spec = SweepSpec {
            inputs: &inputs,
            params: &params,
            methods: &methods,
            seed: self.exp.seed,
            runs: self.runs,
            cell_range: self.cell_range.map(|(a, b)| (a as usize, b as usize)),
            design,
        };
        let t = Instant::now();
        let (cells, cannot) = spec.to_run()?;
        if cannot > 0 {
            note(&format!(
                "{cannot} of the {} design points here not run (rows of -): no start and goal fit the arena with their clearance and distance",
                cells + cannot
            ));
        }
        super::warn_long(&inputs, (cells * methods.len()) as u64 * u64::from(self.runs));
        let pb = progress_bar((cells * methods.len()) as u64 * u64::from(self.runs), "sweep", "runs");
        let file = SweepFile::run(&spec, space, &|| pb.inc(1))?;
        pb.finish_and_clear();
        let best = report::best_cell(&file)?.map_or(String::new(), |(line, _)| line);
        if let Some(dir) = &self.out {
            let files = report::write_sweep_dir(dir, &file)?;
            note(&format!("wrote {} in {}", report::listing(&files), dir.display()));
        }
        out(&report::sweep_report_table(&params, &file.cells, self.runs))?;
        out(&best)?;
        note(&format!(
            "{cells} cells x {} methods x {} runs in {:.2} s",
            methods.len(),
            self.runs,
            t.elapsed().as_secs_f64()
        ));
        Ok(())
    }
}
