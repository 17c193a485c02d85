//! An FMU file unzipped once for its content, into a folder every process shares: the same
//! folders and names as the Python layer's (`eps.unzipped`: `$EPS_UNZIP_DIR`, or
//! `<tmp>/eps_testbed-<uid>-fmus`, a folder `<stem>-<first 32 hex of its SHA-256>` per
//! content), so that a study's processes, whichever master they run, unzip each FMU once.
//! A folder is unzipped aside and renamed, so no process sees half of one; copies unused
//! for a week are removed.

use std::fs;
use std::io::Cursor;
use std::os::unix::fs::{DirBuilderExt, MetadataExt};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use sha2::{Digest, Sha256};

const UNUSED_FOR: Duration = Duration::from_secs(7 * 24 * 3600);

/// The folder the copies go in (made, and checked to be this user's).
pub fn unzip_root() -> Result<PathBuf, String> {
    let root = match std::env::var_os("EPS_UNZIP_DIR").filter(|v| !v.is_empty()) {
        Some(dir) => PathBuf::from(dir),
        None => {
            let uid = fs::metadata("/proc/self")
                .map(|m| m.uid())
                .map_err(|e| format!("/proc/self: {e}"))?;
            std::env::temp_dir().join(format!("eps_testbed-{uid}-fmus"))
        }
    };
    fs::DirBuilder::new()
        .recursive(true)
        .mode(0o700)
        .create(&root)
        .map_err(|e| format!("cannot make {}: {e}", root.display()))?;
    let own = fs::metadata("/proc/self").map(|m| m.uid()).ok();
    let owner = fs::metadata(&root).map(|m| m.uid()).ok();
    if own.is_some() && owner != own {
        return Err(format!(
            "{} belongs to another user: set EPS_UNZIP_DIR to a folder of yours",
            root.display()
        ));
    }
    Ok(root)
}

/// The folder holding `fmu` unzipped (made if it is not there yet).
pub fn unzipped(fmu: &Path) -> Result<PathBuf, String> {
    let bytes = fs::read(fmu).map_err(|e| format!("cannot read {}: {e}", fmu.display()))?;
    let digest: String = Sha256::digest(&bytes)[..16]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let stem = fmu
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "fmu".into());
    let root = unzip_root()?;
    let dir = root.join(format!("{stem}-{digest}"));
    if dir.is_dir() {
        // its last use, for the pruning
        let _ = fs::File::open(&dir).and_then(|f| f.set_modified(SystemTime::now()));
        return Ok(dir);
    }
    prune(&root);
    let mut zip = zip::ZipArchive::new(Cursor::new(&bytes))
        .map_err(|e| format!("{} is not an FMU: not a zip archive ({e})", fmu.display()))?;
    let part = root.join(format!(".{stem}-{digest}.{}", std::process::id()));
    let _ = fs::remove_dir_all(&part);
    let extracted = zip.extract(&part);
    let placed = extracted.map_err(|e| format!("cannot unzip {}: {e}", fmu.display()));
    let placed = placed.and_then(|()| match fs::rename(&part, &dir) {
        Ok(()) => Ok(()),
        // another process made the same copy meanwhile
        Err(_) if dir.is_dir() => Ok(()),
        Err(e) => Err(format!("cannot place {}: {e}", dir.display())),
    });
    let _ = fs::remove_dir_all(&part);
    placed.map(|()| dir)
}

/// Removes copies unused for a week, and unzips left half done for an hour.
fn prune(root: &Path) {
    let Ok(entries) = fs::read_dir(root) else {
        return;
    };
    let now = SystemTime::now();
    for e in entries.flatten() {
        let age = e
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| now.duration_since(t).ok());
        let limit = if e.file_name().to_string_lossy().starts_with('.') {
            Duration::from_secs(3600)
        } else {
            UNUSED_FOR
        };
        if age.is_some_and(|a| a > limit) {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}
