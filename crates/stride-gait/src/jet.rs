//! Second-order jets: a value with its first and second derivatives with respect to the path
//! parameter, and the chain rule on them.

use nalgebra::Vector2;

/// A scalar function of `s` at one point: `f(s)`, `f'(s)`, `f''(s)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    /// Value `f(s)`.
    pub value: f64,
    /// First derivative `f'(s)`.
    pub d1: f64,
    /// Second derivative `f''(s)`.
    pub d2: f64,
}

impl Jet {
    /// A constant: zero derivatives.
    pub fn constant(value: f64) -> Jet {
        Jet {
            value,
            d1: 0.0,
            d2: 0.0,
        }
    }

    /// Chain rule: `self` holds `f(g)`, `f'(g)`, `f''(g)` evaluated at `g = inner.value`;
    /// returns the jet of `f(g(s))`: `(f∘g)' = f' g'`, `(f∘g)'' = f'' g'^2 + f' g''`.
    pub fn compose(self, inner: Jet) -> Jet {
        Jet {
            value: self.value,
            d1: self.d1 * inner.d1,
            d2: self.d2 * inner.d1 * inner.d1 + self.d1 * inner.d2,
        }
    }
}

/// A planar point moving with `s`: position, velocity and acceleration with respect to `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointJet {
    /// Position `p(s)`.
    pub value: Vector2<f64>,
    /// `p'(s)`.
    pub d1: Vector2<f64>,
    /// `p''(s)`.
    pub d2: Vector2<f64>,
}

impl PointJet {
    /// A fixed point.
    pub fn fixed(value: Vector2<f64>) -> PointJet {
        PointJet {
            value,
            d1: Vector2::zeros(),
            d2: Vector2::zeros(),
        }
    }

    /// The point with coordinates `(x(s), z(s))`.
    pub fn from_coordinates(x: Jet, z: Jet) -> PointJet {
        PointJet {
            value: Vector2::new(x.value, z.value),
            d1: Vector2::new(x.d1, z.d1),
            d2: Vector2::new(x.d2, z.d2),
        }
    }

    /// `self - other`, derivative by derivative.
    pub fn minus(&self, other: &PointJet) -> PointJet {
        PointJet {
            value: self.value - other.value,
            d1: self.d1 - other.d1,
            d2: self.d2 - other.d2,
        }
    }
}
