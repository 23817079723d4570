//! The runtime of the remote stores ([`super::postgres`], [`super::s3`]).
//!
//! Their clients (tokio-postgres, object_store) are asynchronous; the storage traits are
//! synchronous because the API runs on blocking threads. One multi-threaded tokio runtime,
//! created at the first use and owned by the storage layer, runs the clients' connection
//! tasks; [`block_on`] drives one request's future on the calling thread with that runtime's
//! reactor and timers. It must not be called from inside an asynchronous task (tokio refuses:
//! it would stall that task's worker), which the API never does.
use std::future::Future;
use std::sync::OnceLock;
use tokio::runtime::{Builder, Runtime};

fn runtime() -> &'static Runtime {
    static RUNTIME: OnceLock<Runtime> = OnceLock::new();
    RUNTIME.get_or_init(|| {
        Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("pharos-storage")
            .enable_all()
            .build()
            .expect("the storage runtime starts")
    })
}

/// Runs `f` to completion on the storage runtime.
pub fn block_on<F: Future>(f: F) -> F::Output {
    runtime().handle().block_on(f)
}
