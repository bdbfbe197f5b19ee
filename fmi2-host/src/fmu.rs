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
//! opens one, and a scenario's `run` one for its check and all its runs), the archives
//! that thread opens are unpacked once and their folder, so their binary's path, is
//! reused by its later opens: the loader then hands back the library it already has.
//! An FMU whose model description says `canBeInstantiatedOnlyOncePerProcess` is
//! unpacked afresh every time, as without the scope. Threads never share a folder, so
//! the cases run in parallel keep their own copies of each library, as before; the
//! cases of one thread share one, as FMI 2.0 allows unless the FMU says otherwise
//! (global state in an FMU's library, if it keeps any, now lives on from one of those
//! cases to the next). The scope keeps each folder's model description too, parsed and
//! checked once: the folder is this process's own and its archive unchanged (the key
//! holds the archive file's length and modification time, that of the outer archive
//! for an FMU inside an SSP), so a later open takes a copy instead of reading and
//! parsing the XML again (`Fmu::open` took 6.8 million instructions of a 10 s case of
//! the point-mass loop, about 7 %).

use std::cell::RefCell;
use std::collections::HashMap;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::archive::{inside, unpack};
use crate::error::{Error, Result};
use crate::library::Library;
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

/// Largest `modelDescription.xml` read (128 MiB): a model of a hundred thousand
/// variables describes them in tens of megabytes; this stops a zip bomb's description
/// from being read into memory whole.
pub const MAX_MODEL_DESCRIPTION_BYTES: u64 = 128 << 20;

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
        // An FMU inside an SSP (`FILE.ssp#entry`) changes when its archive does.
        let file = crate::archive::split_nested(path).map_or(path, |(archive, _)| archive);
        let stamp = fs::metadata(file)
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
    static UNPACKED: RefCell<Option<HashMap<ArchiveKey, Unpacked>>> =
        const { RefCell::new(None) };
}

/// An archive unpacked in a [`ReuseUnpacked`] scope: its folder and its model
/// description, as read and checked by the first [`Fmu::open`].
struct Unpacked {
    dir: Arc<tempfile::TempDir>,
    model_description: ModelDescription,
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

/// The folder and model description this thread's scope holds for `key`, if any.
fn reused(key: &ArchiveKey) -> Option<(Arc<tempfile::TempDir>, ModelDescription)> {
    UNPACKED.with(|u| {
        let u = u.borrow();
        let kept = u.as_ref()?.get(key)?;
        Some((kept.dir.clone(), kept.model_description.clone()))
    })
}

/// Keeps `dir` and its model description for the later opens of `key` on this thread,
/// when a scope is open.
fn keep(key: ArchiveKey, dir: &Arc<tempfile::TempDir>, model_description: &ModelDescription) {
    UNPACKED.with(|u| {
        if let Some(m) = u.borrow_mut().as_mut() {
            m.insert(
                key,
                Unpacked {
                    dir: dir.clone(),
                    model_description: model_description.clone(),
                },
            );
        }
    });
}

impl Fmu {
    /// Reads an FMU's model description and checks it is an FMI 2.0 co-simulation FMU,
    /// without loading its binary (enough for `check` and `info`); in a
    /// [`ReuseUnpacked`] scope, an archive opened before gives its folder and a copy of
    /// the description read then.
    pub fn open(path: &Path) -> Result<Self> {
        let key = (!path.is_dir()).then(|| ArchiveKey::of(path));
        if let Some((temp, model_description)) = key.as_ref().and_then(reused) {
            return Ok(Self {
                path: path.to_owned(),
                model_description,
                root: temp.path().to_owned(),
                library: None,
                _temp: Some(temp),
            });
        }
        let (root, temp) = match &key {
            None => (path.to_owned(), None),
            Some(_) => {
                let temp = Arc::new(unpack(path)?);
                (temp.path().to_owned(), Some(temp))
            }
        };
        let md_path = root.join("modelDescription.xml");
        let too_large = || Error::TooLarge {
            path: path.to_owned(),
            what: "modelDescription.xml",
            limit: MAX_MODEL_DESCRIPTION_BYTES,
        };
        let mut bytes = Vec::new();
        fs::File::open(&md_path)
            .and_then(|f| {
                // Its declared length first, so a larger file is refused unread.
                if f.metadata()?.len() > MAX_MODEL_DESCRIPTION_BYTES {
                    return Ok(None);
                }
                // And at most one byte past the limit, should it grow meanwhile.
                f.take(MAX_MODEL_DESCRIPTION_BYTES + 1)
                    .read_to_end(&mut bytes)
                    .map(Some)
            })
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound if temp.is_some() => Error::Archive {
                    path: path.to_owned(),
                    message: "it has no modelDescription.xml at its root".into(),
                },
                _ => Error::io(inside(path, &root, &md_path), e),
            })?
            .ok_or_else(too_large)?;
        if bytes.len() as u64 > MAX_MODEL_DESCRIPTION_BYTES {
            return Err(too_large());
        }
        let xml = String::from_utf8(bytes).map_err(|e| {
            Error::io(
                inside(path, &root, &md_path),
                std::io::Error::new(std::io::ErrorKind::InvalidData, e),
            )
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
        if let (Some(key), Some(temp)) = (key, &temp) {
            let once = model_description
                .co_simulation
                .as_ref()
                .is_some_and(|cs| cs.only_once_per_process);
            if !once {
                keep(key, temp, &model_description);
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
        let lib = Library::load(&self.binary_path()?).map_err(|e| self.named_outside(e))?;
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
            Error::LoadLibrary { path, message } => Error::LoadLibrary {
                path: rename(path),
                message: message.replace(
                    &self.root.display().to_string(),
                    &self.path.display().to_string(),
                ),
            },
            Error::MissingFunction { path, function } => Error::MissingFunction {
                path: rename(path),
                function,
            },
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

impl Drop for Fmu {
    fn drop(&mut self) {
        // Unload the library before the temporary folder holding it is removed.
        self.library = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_description_over_the_limit_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let md = fs::File::create(dir.path().join("modelDescription.xml")).unwrap();
        // Sparse: no disk is used, and the reader must not read it whole.
        md.set_len(MAX_MODEL_DESCRIPTION_BYTES + 1).unwrap();
        let e = Fmu::open(dir.path()).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{}: its modelDescription.xml is larger than 128 MiB, the most this master \
                 reads",
                dir.path().display()
            )
        );
    }
}
