//! A simulated site on disk: one interchange directory per line
//! (`line1`, `line2`, …, each with its own `truth.json`) and the site's
//! `truth.json` beside them, as `wobble simulate-site` writes it.

use crate::site::{Site, line_name};
use std::path::{Path, PathBuf};
use wobble_survey::{SurveyError, interchange};

/// Why a site could not be written, naming the path.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SiteWriteError {
    /// A file system operation failed.
    #[error("{what} {}: {source}", path.display())]
    Io {
        /// What was being done ("creating", "removing").
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A line or the truth could not be written.
    #[error("writing {}: {source}", path.display())]
    Survey {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: SurveyError,
    },
    /// The site's truth could not be serialised.
    #[error("serialising the site's truth: {0}")]
    Truth(#[from] serde_json::Error),
}

/// Writes `site` under `outdir`: each line directory atomically (as a
/// single simulated line is written), the survey files of lines left from
/// an earlier, larger site removed, and the site's `truth.json` last, so
/// that it names only lines that are all there.
pub fn write_site(outdir: &Path, site: &Site) -> Result<(), SiteWriteError> {
    std::fs::create_dir_all(outdir).map_err(|source| SiteWriteError::Io {
        what: "creating",
        path: outdir.into(),
        source,
    })?;
    for (index, sim) in site.lines.iter().enumerate() {
        let dir = outdir.join(line_name(index));
        interchange::write_survey_dir(&dir, &sim.survey, Some(&sim.truth))
            .map_err(|source| SiteWriteError::Survey { path: dir, source })?;
    }
    remove_stale_lines(outdir, site.lines.len())?;
    let truth_path = outdir.join(interchange::TRUTH_FILE);
    let text = serde_json::to_string_pretty(&site.truth)?;
    interchange::write_atomically(&truth_path, text.as_bytes()).map_err(|source| SiteWriteError::Survey {
        path: truth_path,
        source,
    })
}

/// Removes `lineK` directories beyond the new site's lines that a larger
/// earlier site left, so that `outdir` holds exactly the new site: only the
/// files a survey directory holds are removed, and the directory only if
/// nothing else is in it.
fn remove_stale_lines(outdir: &Path, lines: usize) -> Result<(), SiteWriteError> {
    let names = [
        interchange::INSTALLATION_FILE,
        interchange::ATTITUDE_FILE,
        interchange::NAVIGATION_FILE,
        interchange::BEAMS_FILE,
        interchange::SVP_FILE,
        interchange::TRUTH_FILE,
    ];
    for index in lines.. {
        let dir = outdir.join(line_name(index));
        if !dir.join(interchange::INSTALLATION_FILE).is_file() {
            return Ok(());
        }
        for name in names {
            let path = dir.join(name);
            if path.is_file() {
                std::fs::remove_file(&path).map_err(|source| SiteWriteError::Io {
                    what: "removing",
                    path: path.clone(),
                    source,
                })?;
            }
        }
        let _ = std::fs::remove_dir(&dir);
    }
    Ok(())
}
