//! Reading any supported input into a survey (see `wobble_formats::read_any`).

use anyhow::{Context, Result};
use std::path::Path;
use wobble_survey::Survey;

/// Reads an interchange directory, a binary (`.wbs`) survey, or a Kongsberg
/// `.all` / `.kmall` or GSF file; the conversion's warnings go to stderr.
pub fn read_survey(path: &Path) -> Result<Survey> {
    read_survey_head(path, 1)
}

/// [`read_survey`] for RX head `head` (1-based) of a vendor file with several.
pub fn read_survey_head(path: &Path, head: u8) -> Result<Survey> {
    let (_, survey) = read_heads(path, wobble_formats::Heads::One(head))?
        .pop()
        .context("no survey read")?;
    Ok(survey)
}

/// Parses `--head`: a head number from 1, or `all`.
pub fn parse_heads(text: &str) -> Result<wobble_formats::Heads, String> {
    if text.eq_ignore_ascii_case("all") {
        return Ok(wobble_formats::Heads::All);
    }
    match text.parse::<u8>() {
        Ok(n) if n >= 1 => Ok(wobble_formats::Heads::One(n)),
        _ => Err(format!("`{text}` is not a receive head: give 1, 2, … or all")),
    }
}

/// Reads the chosen RX heads of an input: (name, survey) per head, the name
/// being the path, with the head when the input was read by head; the
/// conversion's warnings go to stderr.
pub fn read_heads(path: &Path, heads: wobble_formats::Heads) -> Result<Vec<(String, Survey)>> {
    let reads = wobble_formats::read_any_heads(path, heads)?;
    let several = reads.len() > 1 || heads != wobble_formats::Heads::One(1);
    Ok(reads
        .into_iter()
        .map(|r| {
            for w in &r.warnings {
                eprintln!("warning: {w}");
            }
            let name = if several {
                format!("{} (head {})", path.display(), r.rx_head)
            } else {
                path.display().to_string()
            };
            (name, r.survey)
        })
        .collect())
}
