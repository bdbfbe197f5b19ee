//! An FMU on disk: unpacked (into a temporary folder removed afterwards, or a folder
//! the user unpacked), its model description read and checked, its binary loaded.
//!
//! Unpacked once per thread in a [`ReuseUnpacked`] scope. Every [`Fmu::open`] of an
//! archive unpacks it into a new temporary folder, so its binary is a new file each
//! time, and a library the dynamic loader cannot unload (a Rust cdylib linked with
//! `-z nodelete`, as this project's FMUs are: see `fmu-arm/build.rs`) stays mapped once
//! per load for the life of the process: about 2 MiB per case of the point-mass loop
//! (its two FMUs), and four memory mappings per library, so a sweep of about 8,000 such
//! cases would reach Linux's default limit of 65,530 mappings per process. While a
//! [`ReuseUnpacked`] scope is open on a thread (each worker of `orchestrator sweep`
//! opens one), the archives that thread opens are unpacked once and their folder, so
//! their binary's path, is reused by its later opens: the loader then hands back the
//! library it already has. An FMU whose model description says
//! `canBeInstantiatedOnlyOncePerProcess` is unpacked afresh every time, as without the
//! scope. Threads never share a folder, so the cases run in parallel keep their own
//! copies of each library, as before; the cases of one thread share one, as FMI 2.0
//! allows unless the FMU says otherwise (global state in an FMU's library, if it keeps
//! any, now lives on from one of those cases to the next).

use std::cell::RefCell;
use std::collections::HashMap;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::{Error, Result};
use fmi2_host::{Error as HostError, Library};
use fmi2_schema::model_description::ModelDescription;

/// The platform folder under `binaries/` for this build, and the library suffix.
pub const PLATFORM: (&str, &str) = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    ("linux64", "so")
} else if cfg!(all(target_os = "linux", target_pointer_width = "32")) {
    ("linux32", "so")
} else if cfg!(all(target_os = "macos", target_pointer_width = "64")) {
    ("darwin64", "dylib")
} else if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
    ("win64", "dll")
} else {
    ("win32", "dll")
};

/// Most entries an FMU archive may hold: a zip of many tiny entries is refused before
/// it fills the temporary folder's file system with inodes.
pub const MAX_ARCHIVE_ENTRIES: usize = 65_536;
/// Most bytes an FMU archive may unpack to (4 GiB). Counted as bytes are written, not
/// from the sizes the archive declares, so a zip bomb with lying headers stops here too.
pub const MAX_UNPACKED_BYTES: u64 = 4 << 30;
/// Prefix of the temporary folders FMUs are unpacked into; the process id follows, so
/// folders left by a killed run can be recognised and removed ([`remove_stale_temp`]).
const TEMP_PREFIX: &str = "exo-cosim-fmu-";

/// A loaded FMU.
#[derive(Debug)]
pub struct Fmu {
    /// The path the user gave (archive or folder).
    pub path: PathBuf,
    /// The parsed model description.
    pub model_description: ModelDescription,
    /// Root of the unpacked FMU.
    pub root: PathBuf,
    library: Option<Arc<Library>>,
    // Removed when the last holder drops it: this Fmu (after the library is unloaded,
    // see Drop), or the thread's ReuseUnpacked scope when the folder is reused.
    _temp: Option<Arc<tempfile::TempDir>>,
}

/// An archive as [`ReuseUnpacked`] knows it: its absolute path, and its length and
/// modification time when it is a file (an archive rewritten since is unpacked again).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct ArchiveKey {
    path: PathBuf,
    stamp: Option<(u64, std::time::SystemTime)>,
}

impl ArchiveKey {
    fn of(path: &Path) -> Self {
        let stamp = fs::metadata(path)
            .ok()
            .and_then(|m| Some((m.len(), m.modified().ok()?)));
        ArchiveKey {
            path: std::path::absolute(path).unwrap_or_else(|_| path.to_owned()),
            stamp,
        }
    }
}

thread_local! {
    /// The folders of the archives this thread unpacked inside a [`ReuseUnpacked`]
    /// scope (None: no scope open).
    static UNPACKED: RefCell<Option<HashMap<ArchiveKey, Arc<tempfile::TempDir>>>> =
        const { RefCell::new(None) };
}

/// While alive, the FMU archives that [`Fmu::open`] opens on this thread are unpacked
/// once, their folder reused by the later opens of the same archive (see the module
/// documentation); when it is dropped, the folders no [`Fmu`] holds any more are removed.
/// A scope opened inside another one does nothing (the outer one keeps the folders).
#[derive(Debug)]
pub struct ReuseUnpacked {
    outer: bool,
    // Tied to its thread: the folders are this thread's.
    _thread: std::marker::PhantomData<*const ()>,
}

impl ReuseUnpacked {
    /// Opens the scope on this thread.
    pub fn begin() -> Self {
        let outer = UNPACKED.with(|u| {
            let mut u = u.borrow_mut();
            let outer = u.is_none();
            if outer {
                *u = Some(HashMap::new());
            }
            outer
        });
        ReuseUnpacked {
            outer,
            _thread: std::marker::PhantomData,
        }
    }

    /// How many archives this thread's scope holds unpacked (0 without a scope).
    pub fn held() -> usize {
        UNPACKED.with(|u| u.borrow().as_ref().map_or(0, HashMap::len))
    }
}

impl Drop for ReuseUnpacked {
    fn drop(&mut self) {
        if self.outer {
            // Taken out first: removing the folders must not run under the borrow.
            let held = UNPACKED.with(|u| u.borrow_mut().take());
            drop(held);
        }
    }
}

/// The folder this thread's scope holds for `key`, if any.
fn reused(key: &ArchiveKey) -> Option<Arc<tempfile::TempDir>> {
    UNPACKED.with(|u| u.borrow().as_ref().and_then(|m| m.get(key).cloned()))
}

/// Keeps `dir` for the later opens of `key` on this thread, when a scope is open.
fn keep(key: ArchiveKey, dir: &Arc<tempfile::TempDir>) {
    UNPACKED.with(|u| {
        if let Some(m) = u.borrow_mut().as_mut() {
            m.insert(key, dir.clone());
        }
    });
}

impl Fmu {
    /// Reads an FMU's model description and checks it is an FMI 2.0 co-simulation FMU,
    /// without loading its binary (enough for `check` and `info`).
    pub fn open(path: &Path) -> Result<Self> {
        let key = (!path.is_dir()).then(|| ArchiveKey::of(path));
        let (root, temp, fresh) = match &key {
            None => (path.to_owned(), None, false),
            Some(key) => match reused(key) {
                Some(temp) => (temp.path().to_owned(), Some(temp), false),
                None => {
                    let temp = Arc::new(unpack(path)?);
                    (temp.path().to_owned(), Some(temp), true)
                }
            },
        };
        let md_path = root.join("modelDescription.xml");
        let mut xml = String::new();
        fs::File::open(&md_path)
            .and_then(|mut f| f.read_to_string(&mut xml))
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound if temp.is_some() => Error::Archive {
                    path: path.to_owned(),
                    message: "it has no modelDescription.xml at its root".into(),
                },
                _ => Error::io(inside(path, &root, &md_path), e),
            })?;
        let model_description = ModelDescription::parse(&xml, &path.display().to_string())?;
        if !model_description.fmi_version.starts_with("2.") {
            return Err(Error::UnsupportedVersion {
                path: path.to_owned(),
                version: model_description.fmi_version.clone(),
            });
        }
        if model_description.co_simulation.is_none() {
            return Err(Error::NoCoSimulation {
                path: path.to_owned(),
            });
        }
        if let (true, Some(key), Some(temp)) = (fresh, key, &temp) {
            let once = model_description
                .co_simulation
                .as_ref()
                .is_some_and(|cs| cs.only_once_per_process);
            if !once {
                keep(key, temp);
            }
        }
        Ok(Self {
            path: path.to_owned(),
            model_description,
            root,
            library: None,
            _temp: temp,
        })
    }

    /// The binary for this platform, `binaries/<platform>/<modelIdentifier>.<ext>`.
    pub fn binary_path(&self) -> Result<PathBuf> {
        let id = &self
            .model_description
            .co_simulation
            .as_ref()
            .expect("checked in open")
            .model_identifier;
        let rel = format!("binaries/{}/{id}.{}", PLATFORM.0, PLATFORM.1);
        let p = self.root.join(&rel);
        if p.is_file() {
            return Ok(p);
        }
        let mut available: Vec<String> = fs::read_dir(self.root.join("binaries"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.path().is_dir())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        available.sort();
        Err(Error::MissingBinary {
            path: self.path.clone(),
            expected: rel,
            available,
        })
    }

    /// Loads the binary (once) and resolves all FMI 2.0 co-simulation functions.
    pub fn load(&mut self) -> Result<Arc<Library>> {
        if let Some(l) = &self.library {
            return Ok(l.clone());
        }
        let lib =
            Library::load(&self.binary_path()?).map_err(|e| self.named_outside(Error::Host(e)))?;
        self.library = Some(lib.clone());
        Ok(lib)
    }

    /// An error naming a file of the unpacked FMU names it inside the archive the user
    /// gave (`ARCHIVE.fmu#binaries/linux64/x.so`), not the temporary folder, which is
    /// gone by the time the user reads the message.
    fn named_outside(&self, e: Error) -> Error {
        if self._temp.is_none() {
            return e;
        }
        let rename = |p: PathBuf| inside(&self.path, &self.root, &p);
        match e {
            Error::Io { path, source } => Error::Io {
                path: rename(path),
                source,
            },
            Error::Host(HostError::LoadLibrary { path, message }) => {
                Error::Host(HostError::LoadLibrary {
                    path: rename(path),
                    message: message.replace(
                        &self.root.display().to_string(),
                        &self.path.display().to_string(),
                    ),
                })
            }
            Error::Host(HostError::MissingFunction { path, function }) => {
                Error::Host(HostError::MissingFunction {
                    path: rename(path),
                    function,
                })
            }
            other => other,
        }
    }

    /// `file://` URI of the FMU's `resources` folder, as `fmi2Instantiate` wants it.
    pub fn resource_uri(&self) -> String {
        let abs = fs::canonicalize(&self.root).unwrap_or_else(|_| self.root.clone());
        let mut uri = String::from("file://");
        for b in abs.join("resources").to_string_lossy().bytes() {
            // Percent-encode everything outside the unreserved set and '/'.
            if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
                uri.push(b as char);
            } else {
                uri.push_str(&format!("%{b:02X}"));
            }
        }
        uri
    }
}

/// Unpacks the archive `path` (an `.fmu`, or `ARCHIVE.ssp#resources/x.fmu`) into a new
/// temporary folder.
fn unpack(path: &Path) -> Result<tempfile::TempDir> {
    // Once per process, before this run adds folders of its own.
    static CLEAN: std::sync::Once = std::sync::Once::new();
    CLEAN.call_once(remove_stale_temp);
    let temp = tempfile::Builder::new()
        .prefix(&format!("{TEMP_PREFIX}{}-", std::process::id()))
        .tempdir()
        .map_err(|e| Error::io(std::env::temp_dir(), e))?;
    match crate::ssp::import::fmu_in_archive(path) {
        // An FMU inside an .ssp (`ARCHIVE.ssp#resources/x.fmu`), read from memory.
        Some(bytes) => unzip(std::io::Cursor::new(bytes?), path, temp.path())?,
        None => {
            let file = fs::File::open(path).map_err(|e| Error::io(path, e))?;
            unzip(file, path, temp.path())?
        }
    }
    Ok(temp)
}

/// `file` (under the unpacked `root`) named as an entry of `archive`.
fn inside(archive: &Path, root: &Path, file: &Path) -> PathBuf {
    match file.strip_prefix(root) {
        Ok(rel) => PathBuf::from(format!("{}#{}", archive.display(), rel.display())),
        Err(_) => file.to_owned(),
    }
}

/// Removes the FMU folders that runs killed before they could clean up (kill -9, a
/// crash inside an FMU) left in the temporary directory: those whose process id is no
/// longer running. Folders of live processes, this one included, are left alone.
pub fn remove_stale_temp() {
    remove_stale_in(&std::env::temp_dir());
}

fn remove_stale_in(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(TEMP_PREFIX))
            .and_then(|rest| rest.split('-').next())
            .and_then(|pid| pid.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) && e.path().is_dir() {
            // Best effort: another run may be removing it at the same time.
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

/// Whether a process with this id runs (on Linux, from /proc; elsewhere assumed, so
/// nothing is removed).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

/// Unpacks a zip archive, refusing entries that would escape `dest` and archives over
/// [`MAX_ARCHIVE_ENTRIES`] entries or [`MAX_UNPACKED_BYTES`] unpacked.
fn unzip(reader: impl Read + std::io::Seek, archive: &Path, dest: &Path) -> Result<()> {
    unzip_limited(
        reader,
        archive,
        dest,
        MAX_ARCHIVE_ENTRIES,
        MAX_UNPACKED_BYTES,
    )
}

fn unzip_limited(
    reader: impl Read + std::io::Seek,
    archive: &Path,
    dest: &Path,
    max_entries: usize,
    max_bytes: u64,
) -> Result<()> {
    let bad = |message: String| Error::Archive {
        path: archive.to_owned(),
        message,
    };
    let mut zip = zip::ZipArchive::new(reader).map_err(|e| bad(e.to_string()))?;
    if zip.len() > max_entries {
        return Err(bad(format!(
            "it has {} entries, more than the {max_entries} an FMU may have",
            zip.len()
        )));
    }
    let mut unpacked = 0u64;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| bad(e.to_string()))?;
        let Some(rel) = entry.enclosed_name() else {
            return Err(bad(format!(
                "entry {:?} points outside the archive",
                entry.name()
            )));
        };
        let out = dest.join(rel);
        if entry.is_dir() {
            fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
            continue;
        }
        if let Some(parent) = out.parent() {
            fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        let name = entry.name().to_owned();
        let mut f = fs::File::create(&out).map_err(|e| Error::io(&out, e))?;
        // One byte more than allowed is read, so that reaching the limit is detected.
        let room = max_bytes - unpacked;
        let n = std::io::copy(&mut (&mut entry).take(room + 1), &mut f)
            .map_err(|e| bad(format!("entry {name:?}: {e}")))?;
        if n > room {
            return Err(bad(format!(
                "it unpacks to more than {max_bytes} bytes (at entry {name:?}); an FMU that large is refused"
            )));
        }
        unpacked += n;
        #[cfg(unix)]
        if let Some(mode) = entry.unix_mode() {
            use std::os::unix::fs::PermissionsExt;
            let _ = fs::set_permissions(&out, fs::Permissions::from_mode(mode & 0o777 | 0o600));
        }
    }
    Ok(())
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // Unload the library before the temporary folder holding it is removed.
        self.library = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// A zip in memory of `entries` (name, bytes).
    fn zip_of(entries: &[(&str, Vec<u8>)]) -> std::io::Cursor<Vec<u8>> {
        let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let opts = zip::write::SimpleFileOptions::default();
        for (name, bytes) in entries {
            z.start_file(*name, opts).unwrap();
            z.write_all(bytes).unwrap();
        }
        let mut c = z.finish().unwrap();
        c.set_position(0);
        c
    }

    #[test]
    fn archives_over_the_byte_limit_are_refused_naming_the_entry() {
        let dir = tempfile::tempdir().unwrap();
        let entries = [("a.txt", vec![b'x'; 600]), ("b.txt", vec![b'y'; 400])];
        // Exactly at the limit: unpacked.
        unzip_limited(zip_of(&entries), Path::new("m.fmu"), dir.path(), 10, 1000).unwrap();
        assert_eq!(fs::read(dir.path().join("b.txt")).unwrap().len(), 400);
        // One byte less: refused at the entry that crosses it. Highly compressible
        // content, as in a zip bomb, is counted unpacked.
        let dir = tempfile::tempdir().unwrap();
        let e = unzip_limited(zip_of(&entries), Path::new("m.fmu"), dir.path(), 10, 999)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.fmu: not a valid FMU archive: it unpacks to more than 999 bytes")
                && e.contains("\"b.txt\""),
            "{e}"
        );
    }

    #[test]
    fn archives_with_too_many_entries_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let entries: Vec<_> = (0..3).map(|i| (["a", "b", "c"][i], vec![1u8])).collect();
        let e = unzip_limited(zip_of(&entries), Path::new("m.fmu"), dir.path(), 2, 1000)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "m.fmu: not a valid FMU archive: it has 3 entries, more than the 2 an FMU may have"
        );
        // Refused before anything is written.
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn stale_folders_of_dead_processes_are_removed_and_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        // A process id that has ended: a child waited for.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let stale = dir.path().join(format!("{TEMP_PREFIX}{dead}-abc"));
        let mine = dir
            .path()
            .join(format!("{TEMP_PREFIX}{}-def", std::process::id()));
        // pid 1 always runs.
        let live = dir.path().join(format!("{TEMP_PREFIX}1-ghi"));
        let other = dir.path().join("exo-cosim-fmu-notapid");
        for d in [&stale, &mine, &live, &other] {
            fs::create_dir_all(d.join("binaries")).unwrap();
        }
        remove_stale_in(dir.path());
        assert!(!stale.exists() || process_alive(dead));
        assert!(mine.exists() && live.exists() && other.exists());
    }
}
