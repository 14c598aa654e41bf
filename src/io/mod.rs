//! File formats at the boundary: recruit's TOML model format, OpenSim `.osim` models, actuator
//! sets and external loads. Everything is converted to SI units and radians here.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(a <= b)` deliberately rejects NaN too

mod decimal;
pub mod external_loads;
mod model_file;
pub mod model_toml;
pub mod osim;

pub(crate) use decimal::parse_fast as parse_f64_fast;
pub use external_loads::{
    ExternalForceSpec, ExternalLoads, ExternalLoadsFile, Interpolation, read_external_loads,
    read_external_loads_file,
};
pub use model_file::{ModelFileError, read_model};
pub use osim::{OsimError, Warning, parse_actuators, parse_osim, read_actuators, read_osim};

/// At most 60 characters of `text` (cut at a character boundary, `…` marking the cut): what an
/// error quotes of an input value, so a 4 MB line is never echoed whole.
pub fn excerpt(text: &str) -> String {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        None => text.to_string(),
        Some((cut, _)) => format!("{}… ({} bytes)", &text[..cut], text.len()),
    }
}

/// Largest magnitude accepted for a number read from any input (table cells, setup values,
/// fixed coordinates): 10⁹ of any SI unit (or degree) is beyond anything a gait analysis
/// measures, and keeps the products and squares of filters, splines and dynamics far from
/// overflow (so a finite input never becomes a NaN output).
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Reads a text input the way every reader does: UTF-8, with a leading byte-order mark
/// dropped and the line ends `\r\n` and a lone `\r` (old Mac) read as `\n`, so files that
/// differ only in these give the same result (and the same line numbers). UTF-16 text (a
/// UTF-16 byte-order mark) and other non-UTF-8 bytes are errors saying so.
pub fn read_input_text(path: &std::path::Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "the file is UTF-16 text (it starts with a UTF-16 byte-order mark); save it as UTF-8",
        ));
    }
    let body = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(&bytes);
    let text = std::str::from_utf8(body).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text: invalid byte at offset {}; save the file as UTF-8",
                e.valid_up_to()
            ),
        )
    })?;
    if text.contains('\r') {
        return Ok(text.replace("\r\n", "\n").replace('\r', "\n"));
    }
    // Valid UTF-8 without `\r`: the bytes become the string as they are (no copy).
    let bom = bytes.len() - body.len();
    let mut bytes = bytes;
    bytes.drain(..bom);
    Ok(String::from_utf8(bytes).expect("checked above"))
}
