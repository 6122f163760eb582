//! Reading the files of results folders and experiment files within bounds: a file larger than
//! its kind may be is refused, naming it, before it is read whole.

use std::path::Path;

use experiment::ExperimentConfig;

use crate::Failure;

/// The text of the file at `path`, refused with [`Failure::Input`] naming it if it holds more
/// than `max_bytes`: its size is looked up before it is read, and no more than `max_bytes` are
/// read of a file that grows meanwhile or has no size (a device, a pipe).
pub(crate) fn read_at_most(path: &Path, max_bytes: u64) -> Result<String, Failure> {
    use std::io::Read as _;
    let fail = |e: std::io::Error| Failure::Input(format!("{}: {e}", path.display()));
    // Opening a pipe blocks until someone writes to it: only regular files are read.
    if !std::fs::metadata(path).map_err(fail)?.is_file() {
        return Err(Failure::Input(format!("{}: not a regular file", path.display())));
    }
    let file = std::fs::File::open(path).map_err(fail)?;
    let size = file.metadata().map_err(fail)?.len();
    check_size(path, size, max_bytes)?;
    let mut bytes = Vec::with_capacity(usize::try_from(size).unwrap_or(0));
    file.take(max_bytes.saturating_add(1)).read_to_end(&mut bytes).map_err(fail)?;
    if bytes.len() as u64 > max_bytes {
        return Err(Failure::Input(format!(
            "{}: holds more than the limit of {max_bytes} bytes ({}) this file may hold",
            path.display(),
            shown_bytes(max_bytes)
        )));
    }
    String::from_utf8(bytes).map_err(|e| Failure::Input(format!("{}: not UTF-8 text: {e}", path.display())))
}

/// Refuses a file at `path` of `size` bytes if it is more than `max_bytes`, naming it.
pub(crate) fn check_size(path: &Path, size: u64, max_bytes: u64) -> Result<(), Failure> {
    if size > max_bytes {
        return Err(Failure::Input(format!(
            "{}: {size} bytes is more than the limit of {max_bytes} bytes ({}) this file may hold",
            path.display(),
            shown_bytes(max_bytes)
        )));
    }
    Ok(())
}

/// A size in bytes for people: `64 MiB`, `2 GiB`.
pub(crate) fn shown_bytes(bytes: u64) -> String {
    const MIB: u64 = 1 << 20;
    const GIB: u64 = 1 << 30;
    if bytes >= GIB && bytes.is_multiple_of(GIB) {
        format!("{} GiB", bytes / GIB)
    } else if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

/// Reads and parses an experiment file, unchecked: a file larger than
/// [`experiment::limits::MAX_CONFIG_FILE_BYTES`] is refused before it is read.
pub(crate) fn read_config(path: &Path) -> Result<ExperimentConfig, Failure> {
    let text = read_at_most(path, experiment::limits::MAX_CONFIG_FILE_BYTES)?;
    ExperimentConfig::parse(&text, path).map_err(|e| Failure::Input(e.to_string()))
}
