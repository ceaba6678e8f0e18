//! Files the CLI writes whole (configs, evaluations, checkpoints, images, embeddings): each is
//! written to a temporary beside it and renamed over it, so a full disk or a killed process
//! never leaves a truncated file or destroys the one that was there. A failed write removes
//! its temporary. (Append-only logs — `metrics.jsonl`, `train.log` — are not rewritten.)

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// Writes `bytes` to `path` atomically: all of them, or the old file untouched.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    write_atomic_with(path, |file| file.write_all(bytes.as_ref()))
}

/// Writes to `path` atomically through `write`, which fills the temporary file.
fn write_atomic_with(path: &Path, write: impl FnOnce(&mut File) -> io::Result<()>) -> Result<()> {
    let temporary = temporary_beside(path);
    let written = File::create(&temporary).and_then(|mut file| {
        write(&mut file)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&temporary, path)
    });
    written.map_err(|e| {
        let _ = fs::remove_file(&temporary);
        anyhow::Error::new(e).context(format!("writing {}", path.display()))
    })
}

/// `.NAME.PID.tmp` in `path`'s folder: on the same file system, so the rename is atomic, and
/// hidden, so `siams table` and a user listing the folder do not take it for a result.
fn temporary_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `value` to `path` atomically as pretty JSON.
pub fn write_json_atomic(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .with_context(|| format!("writing {}", path.display()))?;
    write_atomic(path, text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("siams-files-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = folder("replace");
        let path = dir.join("eval.json");
        write_atomic(&path, "old").unwrap();
        write_atomic(&path, "new").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(entries(&dir), ["eval.json"]);
        fs::remove_dir_all(dir).unwrap();
    }

    /// Regression: on a full disk `siams eval --out` destroyed the old file.
    #[test]
    fn a_write_that_fails_halfway_keeps_the_old_file_and_removes_its_temporary() {
        let dir = folder("halfway");
        let path = dir.join("eval.json");
        write_atomic(&path, "old").unwrap();
        let failed = write_atomic_with(&path, |file| {
            file.write_all(b"ne")?;
            Err(io::Error::new(io::ErrorKind::StorageFull, "no space left"))
        });
        let message = format!("{:#}", failed.unwrap_err());
        assert!(
            message.contains("eval.json") && message.contains("no space"),
            "{message}"
        );
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(entries(&dir), ["eval.json"]);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_rename_that_fails_removes_its_temporary() {
        let dir = folder("rename");
        // A folder in the way: the rename fails after the data was written.
        let path = dir.join("taken");
        fs::create_dir_all(path.join("inside")).unwrap();
        assert!(write_atomic(&path, "data").is_err());
        assert_eq!(entries(&dir), ["taken"]);
        fs::remove_dir_all(dir).unwrap();
    }
}
