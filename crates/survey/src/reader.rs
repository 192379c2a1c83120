//! The format-agnostic reading contract.

use crate::{Survey, SurveyError};
use std::path::Path;

/// Something that turns a file or directory into a [`Survey`]. The
/// interchange reader implements it; vendor readers (.all, .kmall, GSF) do
/// too, in their own crate.
pub trait SurveyReader {
    /// A short name of the format, for messages ("interchange", "kongsberg-all").
    fn format_name(&self) -> &'static str;
    /// Whether this reader recognises `path` (by extension or content).
    fn can_read(&self, path: &Path) -> bool;
    /// Reads the survey.
    fn read(&self, path: &Path) -> Result<Survey, SurveyError>;
}
