//! What to generate (`TownSpec`), how sizes are written ("2km"), and the crate's error type.

use thiserror::Error;

/// Smallest town: below this the grid has no interior junction.
pub const MIN_SIZE_M: f64 = 300.0;
/// Largest town: keeps the file (and the loader's memory) within reason.
pub const MAX_SIZE_M: f64 = 30_000.0;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum TownGenError {
    #[error("invalid town size {input:?}: {reason} (write e.g. \"500m\", \"2km\", \"10km\")")]
    BadSize { input: String, reason: String },
    #[error("town size {size_m} m is out of range: it must be between {MIN_SIZE_M} m and {MAX_SIZE_M} m")]
    SizeOutOfRange { size_m: f64 },
    #[error("invalid town spec: {0}")]
    BadSpec(String),
    /// A geometric construction did not close (a bug, reported rather than written out wrong).
    #[error("internal geometry error: {0}")]
    Geometry(String),
}

/// Parameters of a generated town. Same spec (incl. seed) -> byte-identical OpenDRIVE text.
#[derive(Debug, Clone, PartialEq)]
pub struct TownSpec {
    /// Side of the (square) town in metres; the outer ring road spans it.
    pub size_m: f64,
    /// Seed of every random choice (layout, lane counts, controls, speeds, parking).
    pub seed: u64,
    /// Range of the spacing between parallel streets downtown, metres.
    pub downtown_block_m: (f64, f64),
    /// Range of the spacing between parallel streets in the suburbs, metres.
    pub suburb_block_m: (f64, f64),
    /// Downtown extends this far from the centre along each axis; the spacing then grows over
    /// the same distance again to the suburban range (large towns only).
    pub downtown_radius_m: f64,
    /// Written into the OpenDRIVE header.
    pub name: String,
}

impl Default for TownSpec {
    fn default() -> Self {
        TownSpec {
            size_m: 2000.0,
            seed: 1,
            downtown_block_m: (120.0, 200.0),
            suburb_block_m: (320.0, 540.0),
            downtown_radius_m: 1500.0,
            name: "PribootTown".to_string(),
        }
    }
}

impl TownSpec {
    /// Default town of the given size and seed.
    pub fn new(size_m: f64, seed: u64) -> Self {
        TownSpec {
            size_m,
            seed,
            ..TownSpec::default()
        }
    }

    pub fn validate(&self) -> Result<(), TownGenError> {
        if !self.size_m.is_finite() || !(MIN_SIZE_M..=MAX_SIZE_M).contains(&self.size_m) {
            return Err(TownGenError::SizeOutOfRange {
                size_m: self.size_m,
            });
        }
        for (what, (lo, hi)) in [
            ("downtown_block_m", self.downtown_block_m),
            ("suburb_block_m", self.suburb_block_m),
        ] {
            // Below ~110 m the curved streets between junction mouths get too tight.
            if !(lo.is_finite()
                && hi.is_finite()
                && (110.0..=2000.0).contains(&lo)
                && lo <= hi
                && hi <= 2000.0)
            {
                return Err(TownGenError::BadSpec(format!(
                    "{what} = ({lo}, {hi}): need 110 <= min <= max <= 2000 metres"
                )));
            }
        }
        if !(self.downtown_radius_m.is_finite() && self.downtown_radius_m > 0.0) {
            return Err(TownGenError::BadSpec(format!(
                "downtown_radius_m = {}: must be positive",
                self.downtown_radius_m
            )));
        }
        if self
            .name
            .chars()
            .any(|c| matches!(c, '<' | '>' | '&' | '"' | '\'') || c.is_control())
        {
            return Err(TownGenError::BadSpec(format!(
                "name {:?}: must not contain XML special or control characters",
                self.name
            )));
        }
        Ok(())
    }
}

/// Parses a town size: "2km", "500m", "10 km", "2.5km" or a bare number of metres ("1500").
pub fn parse_size(input: &str) -> Result<f64, TownGenError> {
    let bad = |reason: &str| TownGenError::BadSize {
        input: input.to_string(),
        reason: reason.to_string(),
    };
    let text = input.trim().to_ascii_lowercase();
    if text.is_empty() {
        return Err(bad("empty"));
    }
    let (number, factor) = if let Some(n) = text.strip_suffix("km") {
        (n, 1000.0)
    } else if let Some(n) = text.strip_suffix('m') {
        (n, 1.0)
    } else {
        (text.as_str(), 1.0)
    };
    let number = number.trim();
    if number.is_empty() || !number.chars().all(|c| c.is_ascii_digit() || c == '.') {
        return Err(bad("not a number followed by \"m\" or \"km\""));
    }
    let value: f64 = number.parse().map_err(|_| bad("not a number"))?;
    let metres = value * factor;
    if !(metres.is_finite() && metres > 0.0) {
        return Err(bad("must be a positive length"));
    }
    Ok(metres)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("2km").unwrap(), 2000.0);
        assert_eq!(parse_size("500m").unwrap(), 500.0);
        assert_eq!(parse_size(" 10 KM ").unwrap(), 10_000.0);
        assert_eq!(parse_size("2.5km").unwrap(), 2500.0);
        assert_eq!(parse_size("1500").unwrap(), 1500.0);
    }

    #[test]
    fn bad_sizes_are_rejected_with_the_input_named() {
        for s in ["abc", "", "km", "-1km", "0m", "1e3m", "2 miles", "1.2.3km"] {
            let e = parse_size(s).unwrap_err();
            assert!(matches!(e, TownGenError::BadSize { .. }), "{s}: {e}");
            assert!(e.to_string().contains(&format!("{s:?}")), "{e}");
        }
    }

    #[test]
    fn spec_validation() {
        assert!(TownSpec::new(2000.0, 1).validate().is_ok());
        assert!(TownSpec::new(100.0, 1).validate().is_err());
        assert!(TownSpec::new(f64::NAN, 1).validate().is_err());
        assert!(TownSpec::new(1e6, 1).validate().is_err());
        let mut s = TownSpec::new(2000.0, 1);
        s.downtown_block_m = (200.0, 100.0);
        assert!(s.validate().is_err());
        s = TownSpec::new(2000.0, 1);
        s.name = "a<b".into();
        assert!(s.validate().is_err());
    }
}
