//! Where fragments and scenes live, behind two interfaces so that the HTTP side does not know:
//!
//! - [`BlobStore`]: fragment bytes by SHA-256, and the analysis results derived from them.
//!   [`files::FileBlobStore`] keeps one file per hash under `DATA/blobs/` (one server per data
//!   folder); [`s3::S3BlobStore`] keeps one object per hash in any S3-compatible bucket (several
//!   servers). Both stage an upload locally first ([`staging`]), hashing it as it arrives, so a
//!   blob becomes visible under its hash only whole and verified.
//! - [`SceneStore`]: scenes, every revision of each, edit-key hashes, fragment metadata and the
//!   index of the analysis cache. [`sqlite::SqliteStore`] keeps them in `DATA/pharos.sqlite`
//!   (one server); [`postgres::PgStore`] in PostgreSQL (several servers). In both the revision
//!   check is made atomic by the database: an update locks the scene row (SQLite's write lock,
//!   PostgreSQL's `SELECT … FOR UPDATE`) before it compares the head with the caller's base.
//!
//! [`select`] picks the pair from `--data`, `--database` and `--blobs`. The remote stores are
//! asynchronous clients (tokio-postgres, object_store) behind these synchronous traits: the API
//! runs on blocking threads, and [`remote::block_on`] drives their futures on one runtime of
//! the storage layer.
use std::fmt;
use std::fs::File;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

pub mod files;
pub mod postgres;
pub mod remote;
pub mod s3;
pub mod select;
pub mod sqlite;
pub mod staging;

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

/// Milliseconds since the Unix epoch (the stores' timestamps).
pub(crate) fn now_ms() -> i64 {
    use std::time::{SystemTime, UNIX_EPOCH};
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_millis() as i64).unwrap_or(0)
}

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
    /// Stores the local file `path` as the derived object `name` (an analysis result),
    /// replacing it whole if it exists (derived objects are deterministic: same name, same bytes).
    fn put_derived(&self, name: &str, path: &Path) -> StoreResult<()>;
    /// A derived object whole, or `None`.
    fn open_derived(&self, name: &str) -> StoreResult<Option<Blob>>;
    /// A local folder of this server where results to keep with [`BlobStore::put_derived`]
    /// are written first (the staging folder).
    fn scratch(&self) -> &Path;
    /// What it is, for `/api/status` and logs: `files` or `s3`.
    fn kind(&self) -> &'static str;
}

/// One entry of the analysis cache: the descriptors of a fragment at a list of scales, stored
/// as the derived object `name`.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalysisEntry {
    /// The cache key (hex): the fragment, the scales and the layout's version.
    pub key: String,
    pub fragment: String,
    /// The scales as sent in `X-Pharos-Scales`.
    pub scales: String,
    pub points: u64,
    pub bytes: u64,
}

impl AnalysisEntry {
    /// The derived object's name.
    pub fn object_name(&self) -> String {
        format!("{}.f32", &self.key[..32])
    }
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
    /// The analysis cache's entry `key`, if stored.
    fn analysis(&self, key: &str) -> StoreResult<Option<AnalysisEntry>>;
    /// Records an analysis result (after its object is stored); an existing entry is kept.
    fn put_analysis(&self, entry: &AnalysisEntry) -> StoreResult<()>;
    /// What it is, for `/api/status` and logs: `sqlite` or `postgresql`.
    fn kind(&self) -> &'static str;
}
