//! Writing results: atomically (temporary file, then rename), so that an interrupted run never
//! leaves a truncated file.

use std::path::{Path, PathBuf};

use crate::Failure;

/// Writes `bytes` to a temporary file beside `path`, then renames it into place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| Failure::Other(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|e| Failure::Other(format!("{}: {e}", path.display())))
}
