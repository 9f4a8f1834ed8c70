use std::io::Write;
use std::path::Path;

/// Writes `path` through a temporary file in the same folder and an atomic rename.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    // Named so that the next run into the folder knows one left by a kill mid-write.
    let mut tmp = tempfile::Builder::new()
        .prefix(crate::driver::PARTIAL)
        .tempfile_in(dir.unwrap_or(Path::new(".")))?;
    // A temporary file is private (0600); what a run writes is for others to read too.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    {
        let mut buf = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut buf)?;
        buf.flush()?;
    }
    tmp.as_file().sync_data()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Writes `bytes` at offset `at` of the existing file `path` (its length after the last
/// whole write) and returns the new length. A write that fails (a full disk) cuts the
/// file back to `at`, so it never ends in a partial line, and what follows `at` (a
/// killed run's write after its last checkpoint) is replaced.
pub fn append_at(path: &Path, at: u64, bytes: &[u8]) -> std::io::Result<u64> {
    use std::io::{Seek, SeekFrom};
    let mut file = std::fs::OpenOptions::new().write(true).open(path)?;
    let len = file.metadata()?.len();
    if len < at {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            format!("the file holds {len} bytes where the run had written {at}"),
        ));
    }
    let wrote = (|| {
        file.set_len(at)?;
        file.seek(SeekFrom::Start(at))?;
        file.write_all(bytes)?;
        file.sync_data()
    })();
    match wrote {
        Ok(()) => Ok(at + bytes.len() as u64),
        Err(e) => {
            let _ = file.set_len(at);
            Err(e)
        }
    }
}
