//! Where fragments and scenes live, behind two interfaces so that the HTTP side does not know:
//!
//! - [`BlobStore`]: fragment bytes by SHA-256. [`files::FileBlobStore`] keeps one file per
//!   hash under `DATA/blobs/`, written atomically (temporary file, fsync, rename, fsync of the
//!   directory).
//! - [`SceneStore`]: scenes, every revision of each, edit-key hashes and fragment metadata.
//!   [`sqlite::SqliteStore`] keeps them in `DATA/pharos.sqlite` (WAL, `synchronous=FULL`, one
//!   transaction per write, so an answered write survives a crash of the process or the machine).
//!
//! A deployment that outgrows one machine implements the same two traits on PostgreSQL (the
//! same three tables; the revision check as `SELECT … FOR UPDATE` on the scene row) and on an
//! S3-compatible object store (a blob is staged to a local temporary file as now, validated,
//! then put under its hash as the key; `open` becomes a ranged GET). See the README, "Storage".
use std::fmt;
use std::fs::File;
use std::io::{self, Read};
use std::path::PathBuf;

pub mod files;
pub mod sqlite;

#[derive(Debug)]
pub enum StoreError {
    /// The body was longer than the limit (bytes).
    TooLarge(u64),
    /// The client's stream failed (cut connection, malformed chunking, timeout).
    Client(io::Error),
    /// Our side failed (disk, database).
    Internal(String),
}

impl fmt::Display for StoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StoreError::TooLarge(n) => write!(f, "larger than the limit of {n} bytes"),
            StoreError::Client(e) => write!(f, "the upload was interrupted: {e}"),
            StoreError::Internal(m) => write!(f, "storage error: {m}"),
        }
    }
}

impl From<rusqlite::Error> for StoreError {
    fn from(e: rusqlite::Error) -> Self {
        StoreError::Internal(format!("database: {e}"))
    }
}

pub type StoreResult<T> = Result<T, StoreError>;

/// A blob received into local staging, not yet stored under its hash. Dropping it removes
/// the temporary file.
pub struct Staged {
    /// SHA-256 of the bytes, lowercase hex.
    pub hash: String,
    pub len: u64,
    /// The temporary file (local, even for a remote store: it is validated before it is kept).
    pub path: PathBuf,
}

impl Drop for Staged {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// `len` bytes of a stored blob, to be streamed to a client.
pub enum Blob {
    /// A local file, positioned at the first byte to send.
    File { file: File, len: u64 },
    /// Any other source (a remote object store's ranged GET).
    Reader { reader: Box<dyn Read + Send>, len: u64 },
}

impl Blob {
    pub fn len(&self) -> u64 {
        match self {
            Blob::File { len, .. } | Blob::Reader { len, .. } => *len,
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Reads all of it into memory.
    pub fn read_all(self) -> io::Result<Vec<u8>> {
        let mut bytes = Vec::with_capacity(self.len() as usize);
        match self {
            Blob::File { file, len } => file.take(len).read_to_end(&mut bytes)?,
            Blob::Reader { reader, len } => reader.take(len).read_to_end(&mut bytes)?,
        };
        Ok(bytes)
    }
}

pub trait BlobStore: Send + Sync {
    /// Streams `body` into staging while hashing it; [`StoreError::TooLarge`] as soon as
    /// more than `limit` bytes arrive (nothing beyond the limit is read).
    fn stage(&self, body: &mut dyn Read, limit: u64) -> StoreResult<Staged>;
    /// Stores a staged blob under its hash, durably. `false` if that hash was already stored
    /// (the staged copy is dropped).
    fn commit(&self, staged: Staged) -> StoreResult<bool>;
    /// The length of a stored blob, or `None`.
    fn len(&self, hash: &str) -> StoreResult<Option<u64>>;
    /// `len` bytes of a stored blob from `start`.
    fn open(&self, hash: &str, start: u64, len: u64) -> StoreResult<Blob>;
}

/// What the server knows of a stored fragment without reading it.
#[derive(Clone, Debug, PartialEq)]
pub struct FragmentMeta {
    pub hash: String,
    pub bytes: u64,
    pub points: u64,
    pub has_color: bool,
    pub has_normals: bool,
}

/// One stored revision of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RevisionInfo {
    pub revision: u64,
    /// Milliseconds since the Unix epoch.
    pub created_ms: i64,
    /// Length of the stored document (bytes of JSON).
    pub bytes: u64,
}

/// A scene document as stored (normalised JSON) with its revision.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredScene {
    pub revision: u64,
    pub created_ms: i64,
    pub doc: String,
}

/// The outcome of an update.
#[derive(Clone, Debug, PartialEq)]
pub enum Update {
    /// Stored as this new revision.
    Stored(u64),
    NotFound,
    /// The key did not match.
    Forbidden,
    /// The caller's base revision is not the head: nothing written. Carries the head.
    Stale(StoredScene),
}

pub trait SceneStore: Send + Sync {
    fn put_fragment(&self, meta: &FragmentMeta) -> StoreResult<()>;
    fn fragment(&self, hash: &str) -> StoreResult<Option<FragmentMeta>>;
    /// Creates scene `id` with revision 1. `key_hash`: SHA-256 of its edit key.
    fn create(&self, id: &str, key_hash: &[u8; 32], doc: &str) -> StoreResult<()>;
    /// The head revision (`None`) or a given one.
    fn get(&self, id: &str, revision: Option<u64>) -> StoreResult<Option<StoredScene>>;
    /// Whether `key_hash` is scene `id`'s key; `None` for an unknown scene.
    fn key_matches(&self, id: &str, key_hash: &[u8; 32]) -> StoreResult<Option<bool>>;
    /// Stores `doc` as revision `base + 1` if `key_hash` matches and `base` is the head, in
    /// one transaction.
    fn update(&self, id: &str, key_hash: &[u8; 32], base: u64, doc: &str) -> StoreResult<Update>;
    /// Every revision, oldest first; `None` for an unknown scene.
    fn revisions(&self, id: &str) -> StoreResult<Option<Vec<RevisionInfo>>>;
}
