//! The plain-text interchange format (`interchange.md` §2): reader and
//! atomic writer of a survey directory.

use crate::SurveyError;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` without ever leaving a half-written file: the
/// data go to a temporary file in the same directory, are flushed to disk,
/// then renamed over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SurveyError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(SurveyError::io(path, e));
    }
    Ok(())
}
