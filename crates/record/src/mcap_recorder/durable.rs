//! The durable-file finaliser: a recording to `path` is written to `path.partial` and only a
//! successful finish flushes, fsyncs and renames it to `path`, then fsyncs the directory.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::RecordError;

/// Runs once on the sink after the MCAP summary is written.
pub(super) type Finalizer<W> = Box<dyn FnOnce(&mut W) -> Result<(), RecordError> + Send>;

/// The path a recording to `path` is written under until [`Recorder::finish`](crate::Recorder::finish)
/// succeeds: `path` with `.partial` appended (`run.mcap` → `run.mcap.partial`).
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".partial");
    path.with_file_name(name)
}

/// Flush, fsync `partial`, rename it to `final_path`, fsync the directory.
pub(super) fn file_finalizer(partial: PathBuf, final_path: PathBuf) -> Finalizer<BufWriter<File>> {
    Box::new(move |w: &mut BufWriter<File>| {
        let io = |op: &'static str, path: &Path| {
            let path = path.to_path_buf();
            move |source| RecordError::Io { op, path, source }
        };
        w.flush().map_err(io("flush", &partial))?;
        w.get_ref().sync_all().map_err(io("sync", &partial))?;
        std::fs::rename(&partial, &final_path).map_err(io("rename", &final_path))?;
        sync_parent_dir(&final_path).map_err(io("sync directory of", &final_path))?;
        Ok(())
    })
}

#[cfg(unix)]
fn sync_parent_dir(path: &Path) -> std::io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => File::open(dir)?.sync_all(),
        _ => File::open(".")?.sync_all(),
    }
}

#[cfg(not(unix))]
fn sync_parent_dir(_path: &Path) -> std::io::Result<()> {
    Ok(())
}
