//! Writes the built-in reassembly scene. (Filled by the registration work.)
use crate::error::{CliError, CliResult};
pub fn write(_out: &std::path::Path) -> CliResult {
    Err(CliError::internal("demo reassembly: not built yet"))
}
