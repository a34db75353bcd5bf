//! Status bytes in words.

use clavel_core::PoseError;
use pyo3::prelude::*;

/// (reason name, leg 1-based or 0, sentence) of a status byte; None for 0 or unknown codes
/// (an unknown reason, or a leg nibble past the third leg).
#[pyfunction]
pub(crate) fn describe_status(code: u8) -> Option<(&'static str, u8, String)> {
    let (reason, leg) = PoseError::decode(code)?;
    if leg.is_some_and(|l| l > 2) {
        return None;
    }
    let e = PoseError {
        reason,
        leg,
        by: 0.0,
    };
    Some((reason.name(), leg.map_or(0, |l| l + 1), e.to_string()))
}
