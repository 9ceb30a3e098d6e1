//! A lateral offset of the path as a function of station: knots joined by smoothstep
//! ramps, constant beyond the ends (zero without knots).

/// Lateral offset profile, metres to the right of travel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Offset {
    /// (station, offset), stations increasing.
    pub knots: Vec<(f64, f64)>,
}

impl Offset {
    pub fn zero() -> Offset {
        Offset { knots: Vec::new() }
    }

    /// Ramps from `from` at `s0` to `to` at `s1`.
    pub fn ramp(s0: f64, from: f64, s1: f64, to: f64) -> Offset {
        Offset {
            knots: vec![(s0, from), (s1.max(s0 + 0.1), to)],
        }
    }

    pub fn is_zero(&self) -> bool {
        self.knots.iter().all(|k| k.1 == 0.0)
    }

    pub fn at(&self, s: f64) -> f64 {
        let k = &self.knots;
        match k.len() {
            0 => 0.0,
            1 => k[0].1,
            _ => {
                if s <= k[0].0 {
                    return k[0].1;
                }
                for w in k.windows(2) {
                    let ((s0, a), (s1, b)) = (w[0], w[1]);
                    if s <= s1 {
                        let t = ((s - s0) / (s1 - s0).max(1e-9)).clamp(0.0, 1.0);
                        let t = t * t * (3.0 - 2.0 * t);
                        return a + (b - a) * t;
                    }
                }
                k[k.len() - 1].1
            }
        }
    }

    /// Largest |offset| anywhere.
    pub fn max_abs(&self) -> f64 {
        self.knots.iter().map(|k| k.1.abs()).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_are_smooth_and_constant_outside() {
        let o = Offset {
            knots: vec![(10.0, 0.0), (20.0, -3.0), (30.0, -3.0), (40.0, 0.0)],
        };
        assert_eq!(o.at(0.0), 0.0);
        assert!((o.at(15.0) + 1.5).abs() < 1e-9);
        assert_eq!(o.at(25.0), -3.0);
        assert_eq!(o.at(50.0), 0.0);
        assert_eq!(Offset::zero().at(3.0), 0.0);
    }
}
