//! `sfsl export`: a controller as C for an e-puck, or an arena as a Webots world.

use clap::Args as ClapArgs;
use std::path::PathBuf;

use sfsl::experiment::SavedController;
use sfsl::files::{IoPath, Role};

use super::{CliError, Invocation, Run, bad_flag, inputs, io, note};

/// What `sfsl export` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A controller as one C99 file.
    C,
    /// An arena as a Webots world.
    Wbt,
}

/// `sfsl export`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The controller file (with --format c).
    #[arg(long, value_name = "FILE", required_unless_present = "arena", conflicts_with = "arena")]
    controller: Option<PathBuf>,
    /// The arena file (with --format wbt).
    #[arg(long, value_name = "PATH")]
    arena: Option<PathBuf>,
    #[arg(long, value_enum)]
    format: Format,
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    /// The e-puck's controller named in the world (a directory of the Webots
    /// project's controllers/).
    #[arg(long, value_name = "NAME", default_value = "epuck_sfsl")]
    webots_controller: String,
    /// With --format wbt: the route whose start and goal the world holds (1-based;
    /// one world per route).
    #[arg(long, value_name = "N", default_value_t = 1)]
    route: usize,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = inputs("--controller", &self.controller);
        v.extend(inputs("--arena", &self.arena));
        v.push(io("--out", &self.out, Role::OutFile));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        sfsl::files::check_file_target(&self.out)?;
        let text = match (self.format, &self.controller, &self.arena) {
            (Format::C, Some(c), _) => {
                let saved = SavedController::load(c)?;
                sfsl::export::c::source(&saved, &sfsl::error::path_label(c))
            }
            (Format::Wbt, _, Some(a)) => {
                let cfg = sfsl::config::Config::default();
                let arena = sfsl::experiment::load_arena(a, &cfg)?;
                sfsl::export::wbt::world_of_route_number(
                    &arena,
                    self.route,
                    &self.webots_controller,
                    cfg.robot.radius_cm,
                )?
            }
            (Format::C, None, _) => return Err(bad_flag("--format c", "exports a controller: give --controller FILE")),
            (Format::Wbt, _, None) => return Err(bad_flag("--format wbt", "exports an arena: give --arena PATH")),
        };
        sfsl::files::write_atomic(&self.out, text.as_bytes())?;
        note(&format!("wrote {}", self.out.display()));
        Ok(())
    }
}
