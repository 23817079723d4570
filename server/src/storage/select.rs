//! Which stores a server uses, from its options:
//!
//! | `--database`        | `--blobs`          | scenes                    | blobs                |
//! |---------------------|--------------------|---------------------------|----------------------|
//! | (none)              | (none)             | SQLite `DATA/pharos.sqlite` | files `DATA/blobs/` |
//! | `postgres://…`      | (none)             | PostgreSQL                | files `DATA/blobs/`  |
//! | (none)              | `s3://BUCKET/PREFIX` | SQLite                  | S3                   |
//! | `postgres://…`      | `s3://BUCKET/PREFIX` | PostgreSQL              | S3                   |
//!
//! The data folder always holds what is this server's own: the staging of uploads, the
//! HTTPS authority of `--https`. Several servers share scenes and blobs only through
//! PostgreSQL and S3; SQLite and the blob folder belong to one server.
use super::files::FileBlobStore;
use super::postgres::PgStore;
use super::s3::S3BlobStore;
use super::sqlite::SqliteStore;
use super::{BlobStore, SceneStore};
use std::io;
use std::path::Path;
use std::sync::Arc;

/// The URLs given on the command line (`None`: the data folder's own store).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StorageUrls {
    pub database: Option<String>,
    pub blobs: Option<String>,
}

fn failed(what: &str, e: impl std::fmt::Display) -> io::Error {
    io::Error::other(format!("{what}: {e}"))
}

/// Opens the pair of stores; every error names the store and says why, before the server
/// accepts its first connection.
pub fn open(
    data: &Path,
    urls: &StorageUrls,
) -> io::Result<(Arc<dyn BlobStore>, Arc<dyn SceneStore>)> {
    std::fs::create_dir_all(data)
        .map_err(|e| io::Error::new(e.kind(), format!("data directory {}: {e}", data.display())))?;
    let blobs: Arc<dyn BlobStore> = match urls.blobs.as_deref() {
        None => Arc::new(FileBlobStore::open(data)?),
        Some(url) if url.starts_with("s3://") => {
            Arc::new(S3BlobStore::open(url, &data.join("tmp")).map_err(|e| failed("--blobs", e))?)
        }
        Some(url) => {
            return Err(failed("--blobs", format!("{url:?}: expected s3://BUCKET/PREFIX")))
        }
    };
    let store: Arc<dyn SceneStore> = match urls.database.as_deref() {
        None => Arc::new(
            SqliteStore::open(&data.join("pharos.sqlite")).map_err(|e| failed("database", e))?,
        ),
        Some(url) if url.starts_with("postgres://") || url.starts_with("postgresql://") => {
            Arc::new(PgStore::open(url).map_err(|e| failed("--database", e))?)
        }
        Some(url) => {
            let shown = url.split('@').next_back().unwrap_or("");
            return Err(failed(
                "--database",
                format!("{shown:?}: expected postgres://USER@HOST[:PORT]/DATABASE"),
            ));
        }
    };
    Ok((blobs, store))
}
