//! Numbers as messages show them.

/// `x` for an error message: as Rust prints it when moderate, in e-notation when very large or
/// very small (`1e300`, not three hundred digits).
pub fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::shown;

    #[test]
    fn huge_and_tiny_numbers_are_short() {
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-2.5e-12), "-2.5e-12");
        assert_eq!(shown(3.0), "3");
        assert_eq!(shown(604800.0), "604800");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(0.0), "0");
    }
}
