//! Reporting: what a batch's results become. [`Report`] is the data (`results.json`,
//! what `sfsl merge` combines), [`table()`] Table 1 and [`markdown`] `report.md`,
//! [`Figure`] the SVG figures (the tests are [`crate::stats`]'), [`sweep_table`] and
//! [`heat_map`] a sweep's, [`TestReport`] and [`diff`] what `sfsl test` and `sfsl diff`
//! print, [`arena_check`] and [`arena_warnings`] what the passage check prints,
//! [`write_report_dir`] the atomic writes of an output directory.
//! Reporting reads the running side's results ([`crate::experiment`]); running never
//! imports reporting.

pub(crate) mod arenas;
#[cfg(feature = "calibrate")]
pub(crate) mod calibration;
pub(crate) mod controller;
#[cfg(feature = "figures")]
mod dir;
#[cfg(feature = "figures")]
pub(crate) mod figures;
pub(crate) mod manifest;
pub(crate) mod output;
pub(crate) mod results;
pub(crate) mod sweep;
pub(crate) mod table;

pub use arenas::{MAX_WARNING_SHAPES, arena_check, arena_warnings, check_text, demo_warnings, passage_warning};
#[cfg(all(feature = "figures", feature = "calibrate"))]
pub use calibration::sensitivity_files;
#[cfg(feature = "calibrate")]
pub use calibration::{
    CALIBRATION_STATE, calibration_config, calibration_files, chosen_line, profile_files, sensitivity_table,
};
pub use controller::{RouteRow, TestReport, TestRun, diff};
#[cfg(feature = "figures")]
pub use dir::{merge_into, merge_sweeps, report_files, write_report_dir, write_sweep_dir};
#[cfg(all(feature = "figures", feature = "calibrate"))]
pub use figures::tornado;
#[cfg(feature = "figures")]
pub use figures::{DrawError, Figure, FigureError, heat_map};
pub use manifest::{MANIFEST, MAX_MANIFEST_BYTES, verify_dir};
pub use output::{CONTROLLERS, controller_files, json_bytes, listed_controllers, listing, write_dir, write_json};
pub use results::{ArenaInfo, DemoInfo, LseInfo, MethodRecord, PathRecord, Report, RunRecord, Series, Trace};
pub use sweep::{
    ParamRecord, SweepCell, SweepFile, VsFsl, is_sweep_slice, sweep_methods_table, sweep_report_table,
    sweep_source_matrix, sweep_table,
};
#[cfg(feature = "calibrate")]
pub use sweep::{best_by_objective, best_cell};

pub use table::{Metric, as_controller, code_span, markdown, route_table, table, teacher_line};

/// What writing a report directory can fail with: an output that could not be written
/// (or bad input found on the way), or a figure that could not be drawn. The binary maps
/// both to their exit status.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// An output or an input.
    #[error(transparent)]
    Engine(#[from] crate::error::Error),
    /// A figure.
    #[cfg(feature = "figures")]
    #[error(transparent)]
    Figure(#[from] FigureError),
}

impl From<crate::error::InputError> for ReportError {
    fn from(e: crate::error::InputError) -> Self {
        ReportError::Engine(e.into())
    }
}
