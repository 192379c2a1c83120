//! Reading any supported input into a survey (see `wobble_formats::read_any`),
//! with the user's installation over the input's own.

use anyhow::{Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use wobble_survey::{InstallationPatch, Survey};

/// `--installation FILE.json`, shared by every command that reads a survey.
#[derive(Args, Debug, Clone, Default)]
pub struct InstallationArg {
    /// installation.json (interchange §2) whose keys override or complete the input's
    /// installation; every key but `format` may be left out. A vendor file that lacks what
    /// georeferencing needs (an XTF file gives no waterline) is refused without it.
    #[arg(long, value_name = "FILE.json")]
    pub installation: Option<PathBuf>,
}

impl InstallationArg {
    /// The installation fields the user gave (none without `--installation`).
    pub fn patch(&self) -> Result<InstallationPatch> {
        match &self.installation {
            None => Ok(InstallationPatch::default()),
            Some(path) => wobble_survey::interchange::read_installation_patch(path)
                .with_context(|| format!("reading --installation {}", path.display())),
        }
    }
}

/// Reads an interchange directory, a binary (`.wbs`) survey, or a vendor
/// file; the conversion's warnings go to stderr.
pub fn read_survey(path: &Path, installation: &InstallationPatch) -> Result<Survey> {
    read_survey_head(path, 1, installation)
}

/// [`read_survey`] for RX head `head` (1-based) of a vendor file with several.
pub fn read_survey_head(path: &Path, head: u8, installation: &InstallationPatch) -> Result<Survey> {
    let (_, survey) = read_heads(path, wobble_formats::Heads::One(head), installation)?
        .pop()
        .context("no survey read")?;
    Ok(survey)
}

/// Parses `--head`: a head number from 1, or `all`.
pub fn parse_heads(text: &str) -> Result<wobble_formats::Heads, String> {
    wobble_app::parse::heads(text).map_err(|e| e.to_string())
}

/// Reads the chosen RX heads of an input: (name, survey) per head, the name
/// being the path, with the head when the input was read by head; the
/// conversion's warnings go to stderr.
pub fn read_heads(
    path: &Path,
    heads: wobble_formats::Heads,
    installation: &InstallationPatch,
) -> Result<Vec<(String, Survey)>> {
    read_heads_in(path, heads, installation, &mut None)
}

/// [`read_heads`] in a shared local frame (see [`wobble_app::read_heads_in`]:
/// every vendor file of one command lands in the frame of the first).
pub fn read_heads_in(
    path: &Path,
    heads: wobble_formats::Heads,
    installation: &InstallationPatch,
    origin_deg: &mut Option<(f64, f64)>,
) -> Result<Vec<(String, Survey)>> {
    let reads = wobble_app::read_heads_in(path, heads, installation, origin_deg)?;
    Ok(reads
        .into_iter()
        .map(|r| {
            print_warnings(&r.warnings);
            (r.name, r.survey)
        })
        .collect())
}

/// A reader's warnings, on stderr.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
