//! The terminal workbench (issue 3).
