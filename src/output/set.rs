//! The outputs of one run written as a set (closures C75). Everything goes into a staging
//! directory inside the output directory first; only a complete set is moved into place. A
//! manifest, `.porous-fsi-manifest`, lists what the last run wrote: a new run replaces and removes
//! exactly those files (stale VTK frames, a `fields.csv` of an earlier fluid run) and refuses to
//! overwrite a file it did not write itself, so `--out .` never loses a user's files.

use crate::error::{Error, Result};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The manifest's file name inside the output directory.
pub const MANIFEST: &str = ".porous-fsi-manifest";
const STAGING_PREFIX: &str = ".porous-fsi-staging-";
const HEADER: &str = "# Files written by the last porous-fsi run into this directory (relative paths).\n\
# The next run replaces or removes exactly these; it never touches other files.\n";

/// Names a run may write, checked against unmanaged files before the run starts (the full set,
/// with the files of named parts, `canopy_profile.csv`, is checked again, exactly, before anything
/// is moved).
pub const KNOWN_NAMES: &[&str] = &[
    "history.csv",
    "summary.csv",
    "fields.csv",
    "shell_profile.csv",
    "shell_profile.png",
    "riemann.png",
    "coupling_decay.csv",
    "coupling_decay.png",
    "vtk",
];

/// An output directory being written.
pub struct OutputSet {
    dir: PathBuf,
    staging: PathBuf,
    created_dir: bool,
}

fn write_err(file: &Path, e: impl ToString) -> Error {
    Error::Write { file: file.to_path_buf(), message: e.to_string() }
}

/// The files listed in `dir`'s manifest (empty without one).
pub fn read_manifest(dir: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(dir.join(MANIFEST))
        .map(|t| t.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).map(str::to_string).collect())
        .unwrap_or_default()
}

/// Refuses a directory holding, outside the manifest, a file whose name a run may write.
pub fn check_unmanaged(dir: &Path, names: &[String]) -> Result<()> {
    let managed = read_manifest(dir);
    for name in names {
        let p = dir.join(name);
        let top = name.split('/').next().unwrap_or(name);
        if p.symlink_metadata().is_ok() && !managed.contains(name.as_str()) && !(p.is_dir() && top == name) {
            return Err(Error::Read {
                file: p,
                message: format!(
                    "exists and was not written by porous-fsi (not in {MANIFEST}): it would be overwritten; \
                     move it away or choose another --out"
                ),
            });
        }
    }
    Ok(())
}

impl OutputSet {
    /// Prepares `dir` (created when missing) and an empty staging directory inside it.
    pub fn begin(dir: &Path) -> Result<OutputSet> {
        let known: Vec<String> = KNOWN_NAMES.iter().map(|s| s.to_string()).collect();
        let created_dir = !dir.exists();
        if !created_dir {
            check_unmanaged(dir, &known)?;
        }
        std::fs::create_dir_all(dir).map_err(|e| write_err(dir, e))?;
        // Staging directories of runs that were killed: ours by name, so ours to remove.
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(STAGING_PREFIX) {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
        let staging = dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        std::fs::create_dir(&staging).map_err(|e| write_err(&staging, e))?;
        Ok(OutputSet { dir: dir.to_path_buf(), staging, created_dir })
    }

    /// Where the run writes its files.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Drops what was written (a refused or failed write): the output directory is as before.
    pub fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.staging);
        if self.created_dir {
            let _ = std::fs::remove_dir(&self.dir);
        }
    }

    /// Moves the complete set into place: files of the previous run that this one did not write are
    /// removed, the others replaced, the manifest rewritten. Returns the files written.
    pub fn commit(self) -> Result<Vec<String>> {
        let result = self.commit_inner();
        let _ = std::fs::remove_dir_all(&self.staging);
        result
    }

    fn commit_inner(&self) -> Result<Vec<String>> {
        let mut new = Vec::new();
        list(&self.staging, "", &mut new).map_err(|e| write_err(&self.staging, e))?;
        let new_set: BTreeSet<String> = new.iter().cloned().collect();
        check_unmanaged(&self.dir, &new)?;
        let old = read_manifest(&self.dir);
        // While files move, the manifest claims both sets: a crash leaves nothing unclaimed.
        let union: Vec<&String> = old.union(&new_set).collect();
        write_manifest(&self.dir, &union)?;
        for stale in old.difference(&new_set) {
            let p = self.dir.join(stale);
            if p.is_file() {
                std::fs::remove_file(&p).map_err(|e| write_err(&p, e))?;
            }
        }
        for name in &new {
            let (from, to) = (self.staging.join(name), self.dir.join(name));
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).map_err(|e| write_err(parent, e))?;
            }
            std::fs::rename(&from, &to).map_err(|e| write_err(&to, e))?;
        }
        // A directory that only held stale files of ours (vtk/) goes too, if now empty.
        for stale in old.difference(&new_set) {
            if let Some(parent) = Path::new(stale).parent().filter(|p| !p.as_os_str().is_empty()) {
                let _ = std::fs::remove_dir(self.dir.join(parent));
            }
        }
        write_manifest(&self.dir, &new.iter().collect::<Vec<_>>())?;
        Ok(new)
    }
}

fn write_manifest(dir: &Path, names: &[&String]) -> Result<()> {
    let mut text = HEADER.to_string();
    for n in names {
        text.push_str(n);
        text.push('\n');
    }
    super::table::write_atomic(&dir.join(MANIFEST), text.as_bytes())
}

/// Relative paths (with `/`) of every file under `dir`, sorted.
fn list(dir: &Path, prefix: &str, out: &mut Vec<String>) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.collect::<std::io::Result<_>>()?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let name = format!("{prefix}{}", e.file_name().to_string_lossy());
        if e.file_type()?.is_dir() {
            list(&e.path(), &format!("{name}/"), out)?;
        } else {
            out.push(name);
        }
    }
    Ok(())
}
