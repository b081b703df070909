//! `hb schema`: the JSON Schema of a spec ([`hb_cli::spec::schema`]), for editors.

use crate::output::{json, print_stdout};
use hb_cli::error::CliError;
use hb_cli::spec::schema;

/// Prints the schema.
pub fn run() -> Result<(), CliError> {
    print_stdout(&json::pretty(&schema())?)
}
