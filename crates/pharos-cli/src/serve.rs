//! `pharos serve`: hosts the built web app (and, later, the scenes API) over HTTP.
//! All the work is in the `pharos-server` crate; this module only maps options to its Config.
use crate::error::{CliError, CliResult};
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// TCP port (0: any free port, printed at start).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to listen on (0.0.0.0 to accept other machines).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Folder of the built app (must hold index.html), relative to the current directory.
    #[arg(long, default_value = "web/dist")]
    pub dist: PathBuf,
    /// Worker threads answering requests.
    #[arg(long, default_value_t = 4)]
    pub workers: usize,
}

pub fn run(a: Args) -> CliResult {
    let mut config = pharos_server::Config::new(&a.dist, SocketAddr::new(a.host, a.port));
    config.workers = a.workers;
    let server = pharos_server::Server::bind(&config).map_err(|e| CliError::input(format!("serve: {e}")))?;
    let addr = server.local_addr();
    let host = if addr.ip().is_loopback() { "localhost".to_string() } else { addr.ip().to_string() };
    println!("pharos: serving {} on http://{host}:{}/ (Ctrl-C stops)", a.dist.display(), addr.port());
    server.run();
    Ok(())
}
