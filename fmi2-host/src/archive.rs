//! FMU archives on disk: unpacking a `.fmu` (a zip) into a temporary folder within
//! limits that stop zip bombs, reading an FMU stored inside another archive (an SSP's
//! `resources/x.fmu`, named `ARCHIVE#ENTRY`), and removing the folders of runs that
//! were killed before they could clean up.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Most entries an FMU archive may hold: a zip of many tiny entries is refused before
/// it fills the temporary folder's file system with inodes.
pub const MAX_ARCHIVE_ENTRIES: usize = 65_536;
/// Most bytes an FMU archive may unpack to (4 GiB). Counted as bytes are written, not
/// from the sizes the archive declares, so a zip bomb with lying headers stops here too.
pub const MAX_UNPACKED_BYTES: u64 = 4 << 30;
/// Separator between an archive and an entry inside it in an FMU path:
/// `system.ssp#resources/arm.fmu` is the FMU stored as `resources/arm.fmu` in
/// `system.ssp`.
pub const ENTRY_SEPARATOR: char = '#';
/// Prefix of the temporary folders FMUs are unpacked into; the process id follows, so
/// folders left by a killed run can be recognised and removed ([`remove_stale_temp`]).
const TEMP_PREFIX: &str = "exo-cosim-fmu-";

/// `path` as `(ARCHIVE, ENTRY)` when it names an entry of an existing archive file
/// (`ARCHIVE#ENTRY`), not a file or folder of its own.
pub fn split_nested(path: &Path) -> Option<(&Path, &str)> {
    if path.exists() {
        return None;
    }
    let (archive, entry) = path.to_str()?.rsplit_once(ENTRY_SEPARATOR)?;
    let archive = Path::new(archive);
    archive.is_file().then_some((archive, entry))
}

/// Whether `path` names something an FMU can be opened from: a folder, a file, or an
/// entry of an existing archive (whether that entry exists is found when it is read).
pub fn exists(path: &Path) -> bool {
    path.exists() || split_nested(path).is_some()
}

/// The bytes of the FMU named `ARCHIVE#ENTRY` (see [`split_nested`]); `None` for a
/// path of another form.
pub fn nested_entry(path: &Path) -> Option<Result<Vec<u8>>> {
    let (archive, entry) = split_nested(path)?;
    let bad = |message: String| Error::Entry {
        archive: archive.to_owned(),
        entry: entry.to_owned(),
        message,
    };
    let read = || -> Result<Vec<u8>> {
        let file = fs::File::open(archive).map_err(|e| Error::io(archive, e))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| bad(e.to_string()))?;
        let mut f = zip
            .by_name(entry.trim_start_matches("./"))
            .map_err(|_| bad("the archive has no such entry".into()))?;
        let mut buf = Vec::new();
        // One byte more than allowed is read, so that reaching the limit is detected.
        f.by_ref()
            .take(MAX_UNPACKED_BYTES + 1)
            .read_to_end(&mut buf)
            .map_err(|e| bad(e.to_string()))?;
        if buf.len() as u64 > MAX_UNPACKED_BYTES {
            return Err(bad(format!(
                "the entry is more than {MAX_UNPACKED_BYTES} bytes; an FMU that large is refused"
            )));
        }
        Ok(buf)
    };
    Some(read())
}

/// Unpacks the archive `path` (an `.fmu`, or `ARCHIVE#ENTRY`) into a new temporary
/// folder.
pub fn unpack(path: &Path) -> Result<tempfile::TempDir> {
    // Once per process, before this run adds folders of its own.
    static CLEAN: std::sync::Once = std::sync::Once::new();
    CLEAN.call_once(remove_stale_temp);
    let temp = tempfile::Builder::new()
        .prefix(&format!("{TEMP_PREFIX}{}-", std::process::id()))
        .tempdir()
        .map_err(|e| Error::io(std::env::temp_dir(), e))?;
    match nested_entry(path) {
        // An FMU inside another archive, read from memory.
        Some(bytes) => unzip(std::io::Cursor::new(bytes?), path, temp.path())?,
        None => {
            let file = fs::File::open(path).map_err(|e| Error::io(path, e))?;
            unzip(file, path, temp.path())?
        }
    }
    Ok(temp)
}

/// `file` (under the unpacked `root`) named as an entry of `archive`.
pub fn inside(archive: &Path, root: &Path, file: &Path) -> PathBuf {
    match file.strip_prefix(root) {
        Ok(rel) => PathBuf::from(format!(
            "{}{ENTRY_SEPARATOR}{}",
            archive.display(),
            rel.display()
        )),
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
    fn an_fmu_inside_another_archive_is_read_by_its_entry_name() {
        let dir = tempfile::tempdir().unwrap();
        let outer = dir.path().join("system.ssp");
        let fmu = zip_of(&[("modelDescription.xml", b"<x/>".to_vec())]).into_inner();
        fs::write(
            &outer,
            zip_of(&[("resources/a.fmu", fmu.clone())]).into_inner(),
        )
        .unwrap();
        let nested = PathBuf::from(format!("{}#resources/a.fmu", outer.display()));
        assert!(exists(&nested));
        assert_eq!(nested_entry(&nested).unwrap().unwrap(), fmu);
        // Unpacked like any archive.
        let temp = unpack(&nested).unwrap();
        assert_eq!(
            fs::read(temp.path().join("modelDescription.xml")).unwrap(),
            b"<x/>"
        );
        // An entry the archive does not have is named with the archive.
        let missing = PathBuf::from(format!("{}#resources/b.fmu", outer.display()));
        assert_eq!(
            nested_entry(&missing).unwrap().unwrap_err().to_string(),
            format!(
                "{}: cannot read the FMU \"resources/b.fmu\" inside it: the archive has no such entry",
                outer.display()
            )
        );
        // Neither an existing file nor an entry of one: an ordinary path.
        let nowhere = dir.path().join("none.ssp#resources/a.fmu");
        assert!(!exists(&nowhere) && nested_entry(&nowhere).is_none());
        // A file whose own name holds the separator is that file, not an entry.
        let hashed = dir.path().join("a#b.fmu");
        fs::write(&hashed, b"").unwrap();
        assert!(split_nested(&hashed).is_none() && exists(&hashed));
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
