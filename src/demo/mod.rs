//! Demonstrations: the CSV files and the scripted supervisor.

pub mod file;
pub mod supervisor;

pub use file::{DemoRow, DemoWriter};
pub use supervisor::{Supervisor, write_demo};
