//! Fragment blobs and analysis results in an S3-compatible bucket (`pharos serve --blobs
//! s3://BUCKET/PREFIX`), through object_store's AWS backend: AWS S3, MinIO, Ceph RGW, Garage,
//! s3s-fs… The endpoint, credentials and region come from the usual `AWS_*` variables
//! (`AWS_ENDPOINT_URL`, `AWS_ACCESS_KEY_ID`, `AWS_SECRET_ACCESS_KEY`, `AWS_REGION`,
//! `AWS_ALLOW_HTTP=true` for a plain-HTTP endpoint on a private network).
//!
//! - Keys: `PREFIX/blobs/ab/<sha256>` (content-addressed, immutable) and
//!   `PREFIX/analysis/<name>` (derived, deterministic).
//! - An upload is staged locally while it is hashed ([`super::staging`]) and validated by the
//!   API; then it is sent from the staged file, hashed again as it is read, in one PUT up to
//!   [`MULTIPART_THRESHOLD`] and as a multipart upload of [`PART_SIZE`] parts above. The object
//!   becomes visible only when the PUT or the multipart completion succeeds, and that request
//!   is sent only if the bytes read hash to the staged hash; every request also carries its
//!   SHA-256 (`x-amz-checksum-sha256`), which the object store checks. A server killed midway
//!   leaves no object (an incomplete multipart upload is invisible; a lifecycle rule
//!   `AbortIncompleteMultipartUpload` reclaims its parts).
//! - Range reads are ranged GETs, streamed to the client.
//! - The one thing the process remembers is the length of a blob it has seen stored (up to
//!   [`KNOWN_LENGTHS`] of them): blobs are immutable and never deleted, so this cannot go stale,
//!   and it saves a HEAD before every read. A blob not seen yet is always asked for, so one
//!   that another server stored is found at once.
use super::remote::block_on;
use super::staging::{internal, Staging};
use super::{Blob, BlobStore, Staged, StoreError, StoreResult};
use bytes::Bytes;
use futures_util::stream::{BoxStream, StreamExt};
use object_store::aws::{AmazonS3Builder, AmazonS3ConfigKey, Checksum};
use object_store::path::Path as Key;
use object_store::prefix::PrefixStore;
use object_store::{
    ClientConfigKey, GetOptions, GetRange, ObjectStore, ObjectStoreExt, PutPayload, RetryConfig,
    WriteMultipart,
};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::fs::File;
use std::io::{self, Read};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Blobs up to this size are sent in one PUT.
pub const MULTIPART_THRESHOLD: u64 = 16 * 1024 * 1024;
/// The part size of a multipart upload (S3's minimum is 5 MiB).
pub const PART_SIZE: usize = 8 * 1024 * 1024;
/// Parts in flight at once during a multipart upload.
const PARTS_IN_FLIGHT: usize = 4;
/// Blob lengths remembered (forgotten all at once when full: a few MB at most).
pub const KNOWN_LENGTHS: usize = 65_536;

pub struct S3BlobStore {
    store: Arc<dyn ObjectStore>,
    staging: Staging,
    /// hash → length of blobs seen stored.
    known: Mutex<HashMap<String, u64>>,
}

fn s3(what: &str, e: object_store::Error) -> StoreError {
    StoreError::Internal(format!("object store, {what}: {e}"))
}

fn blob_key(hash: &str) -> Key {
    Key::from(format!("blobs/{}/{hash}", &hash[..2]))
}

fn derived_key(name: &str) -> StoreResult<Key> {
    if name.is_empty() || !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'.') {
        return Err(StoreError::Internal(format!("not a derived object name: {name:?}")));
    }
    Ok(Key::from(format!("analysis/{name}")))
}

/// `s3://BUCKET/PREFIX` → (bucket, prefix without slashes at its ends).
pub fn parse_url(url: &str) -> Result<(String, String), String> {
    let u = url::Url::parse(url).map_err(|e| format!("blob store URL {url:?}: {e}"))?;
    if u.scheme() != "s3" {
        return Err(format!("blob store URL {url:?}: expected s3://BUCKET/PREFIX"));
    }
    let bucket = u.host_str().unwrap_or("").to_string();
    if bucket.is_empty() {
        return Err(format!("blob store URL {url:?}: no bucket (s3://BUCKET/PREFIX)"));
    }
    if u.query().is_some() || u.fragment().is_some() {
        return Err(format!("blob store URL {url:?}: no query or fragment is allowed"));
    }
    Ok((bucket, u.path().trim_matches('/').to_string()))
}

impl S3BlobStore {
    /// Opens `s3://BUCKET/PREFIX` with the `AWS_*` settings of the environment, staging
    /// uploads in `staging` (a local folder of this server). Checks at once that the bucket
    /// exists (a listing) and that this server may write and delete under the prefix (a probe
    /// object),
    /// so a wrong endpoint, wrong credentials or a missing bucket fail the start, not the
    /// first upload.
    pub fn open(url: &str, staging: &Path) -> StoreResult<S3BlobStore> {
        let (bucket, prefix) = parse_url(url).map_err(StoreError::Internal)?;
        // reqwest's rustls is built without a crypto provider: ring's, as the HTTPS side
        // (see tls.rs for why ring).
        #[allow(deprecated)]
        let _ = rustls::crypto::ring::default_provider().install_default();
        let mut builder = AmazonS3Builder::from_env()
            .with_bucket_name(&bucket)
            .with_checksum_algorithm(Checksum::SHA256)
            .with_retry(RetryConfig {
                max_retries: 3,
                retry_timeout: Duration::from_secs(30),
                ..RetryConfig::default()
            });
        if std::env::var_os("AWS_CONNECT_TIMEOUT").is_none() {
            builder = builder
                .with_config(AmazonS3ConfigKey::Client(ClientConfigKey::ConnectTimeout), "5s");
        }
        let s3 = builder.build().map_err(|e| s3("configuration", e))?;
        let store: Arc<dyn ObjectStore> = if prefix.is_empty() {
            Arc::new(s3)
        } else {
            Arc::new(PrefixStore::new(s3, prefix.as_str()))
        };
        let staging = Staging::open(staging).map_err(|e| internal("staging", e))?;
        let this = S3BlobStore { store, staging, known: Mutex::default() };
        this.probe().map_err(|e| match e {
            StoreError::Internal(m) => StoreError::Internal(format!("{url}: {m}")),
            e => e,
        })?;
        Ok(this)
    }

    fn probe(&self) -> StoreResult<()> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let key = Key::from(format!("probe/{}-{nanos}", std::process::id()));
        block_on(async {
            // A listing first: some servers (s3s-fs) create a missing bucket on a PUT.
            self.store
                .list_with_delimiter(Some(&Key::from("probe")))
                .await
                .map_err(|e| s3("listing the bucket", e))?;
            self.store
                .put(&key, PutPayload::from_static(b"pharos"))
                .await
                .map_err(|e| s3("writing a probe object", e))?;
            self.store.delete(&key).await.map_err(|e| s3("deleting the probe object", e))
        })
    }

    /// Sends the local file `path` as `key`, verifying as it reads that its bytes hash to
    /// `hash` (when given) before the object is made visible.
    fn send(&self, path: &Path, key: &Key, hash: Option<&str>) -> StoreResult<()> {
        let mut file = File::open(path).map_err(|e| internal("staged upload", e))?;
        let len = file.metadata().map_err(|e| internal("staged upload", e))?.len();
        let mut hasher = Sha256::new();
        let verify = |hasher: Sha256| -> StoreResult<()> {
            match hash {
                Some(h) if crate::ids::hex(&hasher.finalize()) != h => Err(StoreError::Internal(
                    format!("the staged upload no longer hashes to {h}: not stored"),
                )),
                _ => Ok(()),
            }
        };
        if len <= MULTIPART_THRESHOLD {
            let mut bytes = Vec::with_capacity(len as usize);
            file.read_to_end(&mut bytes).map_err(|e| internal("staged upload", e))?;
            hasher.update(&bytes);
            verify(hasher)?;
            block_on(self.store.put(key, PutPayload::from(bytes)))
                .map_err(|e| s3("storing a blob", e))?;
            return Ok(());
        }
        block_on(async {
            let upload = self.store.put_multipart(key).await.map_err(|e| s3("multipart", e))?;
            let mut writer = WriteMultipart::new_with_chunk_size(upload, PART_SIZE);
            let mut buf = vec![0u8; PART_SIZE];
            let outcome: StoreResult<()> = async {
                loop {
                    let n = read_full(&mut file, &mut buf).map_err(|e| internal("staged", e))?;
                    if n == 0 {
                        return Ok(());
                    }
                    hasher.update(&buf[..n]);
                    writer
                        .wait_for_capacity(PARTS_IN_FLIGHT)
                        .await
                        .map_err(|e| s3("multipart part", e))?;
                    writer.write(&buf[..n]);
                }
            }
            .await;
            match outcome.and_then(|()| verify(hasher)) {
                Ok(()) => {
                    writer.finish().await.map(|_| ()).map_err(|e| s3("multipart completion", e))
                }
                Err(e) => {
                    let _ = writer.abort().await;
                    Err(e)
                }
            }
        })
    }

    fn remember(&self, hash: &str, len: u64) {
        let mut known = self.known.lock().unwrap_or_else(|p| p.into_inner());
        if known.len() >= KNOWN_LENGTHS {
            known.clear();
        }
        known.insert(hash.to_string(), len);
    }

    fn reader(&self, key: &Key, start: u64, len: u64) -> StoreResult<Blob> {
        if len == 0 {
            return Ok(Blob::Reader { reader: Box::new(io::empty()), len: 0 });
        }
        let options = GetOptions {
            range: Some(GetRange::Bounded(start..start + len)),
            ..GetOptions::default()
        };
        let result = block_on(self.store.get_opts(key, options)).map_err(|e| s3("reading", e))?;
        let reader = StreamRead { stream: result.into_stream(), chunk: Bytes::new() };
        Ok(Blob::Reader { reader: Box::new(reader), len })
    }
}

/// Reads until `buf` is full or the file ends.
fn read_full(file: &mut File, buf: &mut [u8]) -> io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match file.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// An object's byte stream as a blocking reader (read on the API's blocking threads).
struct StreamRead {
    stream: BoxStream<'static, object_store::Result<Bytes>>,
    chunk: Bytes,
}

impl Read for StreamRead {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        while self.chunk.is_empty() {
            match block_on(self.stream.next()) {
                Some(Ok(b)) => self.chunk = b,
                Some(Err(e)) => return Err(io::Error::other(e)),
                None => return Ok(0),
            }
        }
        let n = buf.len().min(self.chunk.len());
        buf[..n].copy_from_slice(&self.chunk.split_to(n));
        Ok(n)
    }
}

impl BlobStore for S3BlobStore {
    fn stage(&self, body: &mut dyn Read, limit: u64) -> StoreResult<Staged> {
        self.staging.stage(body, limit)
    }

    fn commit(&self, staged: Staged) -> StoreResult<bool> {
        let key = blob_key(&staged.hash);
        if self.len(&staged.hash)?.is_some() {
            return Ok(false);
        }
        self.send(&staged.path, &key, Some(&staged.hash))?;
        self.remember(&staged.hash, staged.len);
        Ok(true)
    }

    fn len(&self, hash: &str) -> StoreResult<Option<u64>> {
        if !pharos_scene::is_valid_hash(hash) {
            return Ok(None);
        }
        if let Some(&len) = self.known.lock().unwrap_or_else(|p| p.into_inner()).get(hash) {
            return Ok(Some(len));
        }
        match block_on(self.store.head(&blob_key(hash))) {
            Ok(meta) => {
                self.remember(hash, meta.size);
                Ok(Some(meta.size))
            }
            Err(object_store::Error::NotFound { .. }) => Ok(None),
            Err(e) => Err(s3("looking up a blob", e)),
        }
    }

    fn open(&self, hash: &str, start: u64, len: u64) -> StoreResult<Blob> {
        if !pharos_scene::is_valid_hash(hash) {
            return Err(StoreError::Internal(format!("not a blob hash: {hash:?}")));
        }
        self.reader(&blob_key(hash), start, len)
    }

    fn put_derived(&self, name: &str, path: &Path) -> StoreResult<()> {
        self.send(path, &derived_key(name)?, None)
    }

    fn open_derived(&self, name: &str) -> StoreResult<Option<Blob>> {
        let key = derived_key(name)?;
        let size = match block_on(self.store.head(&key)) {
            Ok(meta) => meta.size,
            Err(object_store::Error::NotFound { .. }) => return Ok(None),
            Err(e) => return Err(s3("looking up an analysis", e)),
        };
        self.reader(&key, 0, size).map(Some)
    }

    fn scratch(&self) -> &Path {
        self.staging.dir()
    }

    fn kind(&self) -> &'static str {
        "s3"
    }
}

#[cfg(test)]
mod tests {
    use super::parse_url;

    #[test]
    fn urls() {
        assert_eq!(parse_url("s3://b/p/q/").unwrap(), ("b".into(), "p/q".into()));
        assert_eq!(parse_url("s3://bucket").unwrap(), ("bucket".into(), String::new()));
        assert!(parse_url("http://b/p").is_err());
        assert!(parse_url("s3:///p").is_err());
        assert!(parse_url("s3://b/p?x=1").is_err());
        assert!(parse_url("not a url").is_err());
    }
}
