//! The one range check behind every "invalid KEY = VALUE: expected ..." error of the crate
//! (drag inducers, planar parameters, 3D options, generator parameters, stand-alone scenes),
//! and of the lab's scene checks.

/// A number that is non-finite or out of its range: which field, the value, what was expected.
/// Each module's error type converts it into its own variant (`From`), so `?` carries it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Invalid {
    /// The field, key or flag that was checked.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What was expected, for the message.
    pub expected: &'static str,
}

/// `Ok` when `value` is finite and `ok` holds; otherwise [`Invalid`] naming `field`.
pub fn require(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), Invalid> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Invalid {
            field,
            value,
            expected,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_or_out_of_range_is_invalid() {
        assert!(require("x", 1.0, true, "").is_ok());
        assert_eq!(require("x", 1.0, false, "> 2").unwrap_err().field, "x");
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            // Non-finite fails even when the range test (NaN > 0 is false, inf > 0 true) passes.
            assert!(require("x", v, true, "finite").is_err());
        }
    }
}
