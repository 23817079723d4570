//! The one error type of the command line: a one-line message and an exit code.

#[derive(Debug)]
pub struct CliError {
    pub message: String,
    /// 2 for bad input or usage, 1 for a failure of the program itself.
    pub code: i32,
}

impl CliError {
    /// Bad input: exit code 2.
    pub fn input(message: impl Into<String>) -> Self {
        CliError { message: message.into(), code: 2 }
    }
    /// Anything else that went wrong: exit code 1.
    pub fn internal(message: impl Into<String>) -> Self {
        CliError { message: message.into(), code: 1 }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

pub type CliResult = Result<(), CliError>;
