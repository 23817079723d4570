//! Local staging of an upload: the body is streamed to a private temporary file while it is
//! hashed (SHA-256), cut as soon as it passes the limit, and fsynced. Every blob store keeps a
//! blob only from a staged file, so a blob is stored under its hash only once it is whole and
//! its hash is known, and the upload can be validated (parsed) before anything is kept.
use super::{Staged, StoreError, StoreResult};
use sha2::{Digest, Sha256};
use std::fs::{self, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

pub struct Staging {
    dir: PathBuf,
    counter: AtomicU64,
}

pub(crate) fn internal(what: &str, e: io::Error) -> StoreError {
    StoreError::Internal(format!("{what}: {e}"))
}

impl Staging {
    /// Creates `dir` and empties it (uploads cut by a crash). The folder belongs to this
    /// server: two servers never share one.
    pub fn open(dir: &Path) -> io::Result<Staging> {
        fs::create_dir_all(dir).map_err(|e| {
            io::Error::new(e.kind(), format!("staging folder {}: {e}", dir.display()))
        })?;
        for entry in fs::read_dir(dir)? {
            let _ = fs::remove_file(entry?.path());
        }
        Ok(Staging { dir: dir.to_path_buf(), counter: AtomicU64::new(0) })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Streams `body` into a new staged file; [`StoreError::TooLarge`] as soon as more than
    /// `limit` bytes arrive (nothing beyond the limit is read).
    pub fn stage(&self, body: &mut dyn Read, limit: u64) -> StoreResult<Staged> {
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let path = self.dir.join(format!("upload-{}-{n}", std::process::id()));
        let mut file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| internal("staging", e))?;
        // From here on, dropping `staged` removes the file.
        let mut staged = Staged { hash: String::new(), len: 0, path };
        let mut hasher = Sha256::new();
        let mut buf = vec![0u8; 256 * 1024];
        loop {
            let n = match body.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(StoreError::Client(e)),
            };
            staged.len += n as u64;
            if staged.len > limit {
                return Err(StoreError::TooLarge(limit));
            }
            hasher.update(&buf[..n]);
            file.write_all(&buf[..n]).map_err(|e| internal("staging", e))?;
        }
        file.sync_all().map_err(|e| internal("staging fsync", e))?;
        staged.hash = crate::ids::hex(&hasher.finalize());
        Ok(staged)
    }
}
