//! Fragment blobs as files: `DATA/blobs/ab/abcdef…` (the first two hex digits as a folder),
//! staged in `DATA/tmp/` while they arrive.
use super::staging::{internal, Staging};
use super::{Blob, BlobStore, Staged, StoreError, StoreResult};
use std::fs::{self, File};
use std::io::{self, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

pub struct FileBlobStore {
    blobs: PathBuf,
    derived: PathBuf,
    staging: Staging,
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
    /// Creates `root/blobs`, `root/analysis` and the staging folder `root/tmp`, and empties
    /// `tmp` (uploads cut by a crash). One server per `root`.
    pub fn open(root: &Path) -> io::Result<FileBlobStore> {
        let blobs = root.join("blobs");
        let derived = root.join("analysis");
        fs::create_dir_all(&blobs)?;
        fs::create_dir_all(&derived)?;
        for e in fs::read_dir(&derived)?.flatten() {
            if e.file_name().to_string_lossy().ends_with(".tmp") {
                let _ = fs::remove_file(e.path());
            }
        }
        Ok(FileBlobStore { blobs, derived, staging: Staging::open(&root.join("tmp"))? })
    }

    fn path_of(&self, hash: &str) -> PathBuf {
        self.blobs.join(&hash[..2]).join(hash)
    }

    fn derived_path(&self, name: &str) -> StoreResult<PathBuf> {
        if name.is_empty() || !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'.') {
            return Err(StoreError::Internal(format!("not a derived object name: {name:?}")));
        }
        Ok(self.derived.join(name))
    }
}

impl BlobStore for FileBlobStore {
    fn stage(&self, body: &mut dyn Read, limit: u64) -> StoreResult<Staged> {
        self.staging.stage(body, limit)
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

    fn put_derived(&self, name: &str, path: &Path) -> StoreResult<()> {
        let dest = self.derived_path(name)?;
        // The result was written in this store's staging folder, on the same file system:
        // moved in one rename; a copy (then a rename) from anywhere else.
        if fs::rename(path, &dest).is_err() {
            let tmp = dest.with_extension("tmp");
            fs::copy(path, &tmp).map_err(|e| internal("analysis", e))?;
            File::open(&tmp).and_then(|f| f.sync_all()).map_err(|e| internal("analysis", e))?;
            fs::rename(&tmp, &dest).map_err(|e| internal("analysis", e))?;
        }
        sync_dir(&self.derived).map_err(|e| internal("analysis folder fsync", e))
    }

    fn open_derived(&self, name: &str) -> StoreResult<Option<Blob>> {
        match File::open(self.derived_path(name)?) {
            Ok(file) => {
                let len = file.metadata().map_err(|e| internal("analysis", e))?.len();
                Ok(Some(Blob::File { file, len }))
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(internal("analysis", e)),
        }
    }

    fn scratch(&self) -> &Path {
        self.staging.dir()
    }

    fn kind(&self) -> &'static str {
        "files"
    }
}
