//! Writes the built-in analysis object. (Filled by the demo work.)
use crate::error::{CliError, CliResult};
pub fn write(_out: &std::path::Path) -> CliResult {
    Err(CliError::internal("demo analysis: not built yet"))
}
