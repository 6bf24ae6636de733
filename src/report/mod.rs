//! Reporting: what a batch's results become. [`Report`] is the data (`results.json`,
//! what `sfsl merge` combines), [`table`](mod@table) Table 1 and `report.md`, [`figures`] the SVG
//! figures, [`stats`] the tests, [`sweep`] a sweep's table and heat maps, [`output`]
//! the atomic writes. Reporting reads the running side's results
//! ([`crate::experiment`]); running never imports reporting.

pub mod controller;
pub mod figures;
pub mod manifest;
pub mod output;
pub mod results;
pub mod stats;
pub mod sweep;
pub mod table;

pub use figures::{DrawError, FigureError};
pub use manifest::verify_dir;
pub use output::{
    check_dir_target, check_file_target, controller_files, listed_controllers, write_atomic, write_json,
    write_report_dir,
};
pub use results::Report;
pub use table::{Metric, markdown, table};

/// What writing a report directory can fail with: an output that could not be written
/// (or bad input found on the way), or a figure that could not be drawn. The binary maps
/// both to their exit status.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// An output or an input.
    #[error(transparent)]
    Engine(#[from] crate::error::Error),
    /// A figure.
    #[error(transparent)]
    Figure(#[from] FigureError),
}

impl From<crate::error::InputError> for ReportError {
    fn from(e: crate::error::InputError) -> Self {
        ReportError::Engine(e.into())
    }
}
