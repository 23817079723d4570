//! Fragment blobs as files: `DATA/blobs/ab/abcdef…` (the first two hex digits as a folder),
//! staged in `DATA/tmp/` while they arrive.
use super::{Blob, BlobStore, Staged, StoreError, StoreResult};
use sha2::{Digest, Sha256};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

pub struct FileBlobStore {
    blobs: PathBuf,
    tmp: PathBuf,
    counter: AtomicU64,
}

fn internal(what: &str, e: io::Error) -> StoreError {
    StoreError::Internal(format!("{what}: {e}"))
}

/// fsync of a directory, so that a rename into it is durable.
fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

impl FileBlobStore {
    /// Creates `root/blobs` and `root/tmp`, and empties `tmp` (uploads cut by a crash).
    pub fn open(root: &Path) -> io::Result<FileBlobStore> {
        let blobs = root.join("blobs");
        let tmp = root.join("tmp");
        fs::create_dir_all(&blobs)?;
        fs::create_dir_all(&tmp)?;
        for entry in fs::read_dir(&tmp)? {
            let _ = fs::remove_file(entry?.path());
        }
        Ok(FileBlobStore { blobs, tmp, counter: AtomicU64::new(0) })
    }

    fn path_of(&self, hash: &str) -> PathBuf {
        self.blobs.join(&hash[..2]).join(hash)
    }
}

impl BlobStore for FileBlobStore {
    fn stage(&self, body: &mut dyn Read, limit: u64) -> StoreResult<Staged> {
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let path = self.tmp.join(format!("upload-{}-{n}", std::process::id()));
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

    fn commit(&self, staged: Staged) -> StoreResult<bool> {
        let dest = self.path_of(&staged.hash);
        if dest.is_file() {
            return Ok(false);
        }
        let dir = dest.parent().expect("a blob path has a folder");
        fs::create_dir_all(dir).map_err(|e| internal("blob folder", e))?;
        // rename is atomic: a reader sees no file or the whole file, never a part.
        fs::rename(&staged.path, &dest).map_err(|e| internal("storing the blob", e))?;
        sync_dir(dir).map_err(|e| internal("blob folder fsync", e))?;
        Ok(true)
    }

    fn len(&self, hash: &str) -> StoreResult<Option<u64>> {
        if !pharos_scene::is_valid_hash(hash) {
            return Ok(None);
        }
        match fs::metadata(self.path_of(hash)) {
            Ok(m) if m.is_file() => Ok(Some(m.len())),
            Ok(_) => Ok(None),
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(internal("blob", e)),
        }
    }

    fn open(&self, hash: &str, start: u64, len: u64) -> StoreResult<Blob> {
        if !pharos_scene::is_valid_hash(hash) {
            return Err(StoreError::Internal(format!("not a blob hash: {hash:?}")));
        }
        let mut file = File::open(self.path_of(hash)).map_err(|e| internal("blob", e))?;
        file.seek(SeekFrom::Start(start)).map_err(|e| internal("blob", e))?;
        Ok(Blob::File { file, len })
    }
}
