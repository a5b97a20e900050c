//! Boundaries per axis: open, penalty walls, or periodic with the minimum-image convention.

/// What bounds the domain along one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// Unbounded.
    Open,
    /// Two flat, frictionless penalty walls at `lo` and `hi` (CellSim3D's rigid box faces).
    Wall {
        /// Position of the lower wall.
        lo: f64,
        /// Position of the upper wall.
        hi: f64,
    },
    /// Periodic with period `hi - lo`; distances use the minimum image.
    Periodic {
        /// Lower end of the periodic cell.
        lo: f64,
        /// Upper end of the periodic cell.
        hi: f64,
    },
}

impl Axis {
    /// Length of the periodic cell, if periodic.
    #[inline]
    pub fn period(&self) -> Option<f64> {
        match *self {
            Axis::Periodic { lo, hi } => Some(hi - lo),
            _ => None,
        }
    }

    /// The bounds of a wall or periodic axis.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match *self {
            Axis::Open => None,
            Axis::Wall { lo, hi } | Axis::Periodic { lo, hi } => Some((lo, hi)),
        }
    }
}

/// The domain: one [`Axis`] per coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// x, y and z axes.
    pub axes: [Axis; 3],
}

impl Domain {
    /// A domain open on every axis.
    pub fn open() -> Domain {
        Domain {
            axes: [Axis::Open; 3],
        }
    }

    /// The epithelial slab: open in x and y, walls at `z = 0` and `z = thickness`.
    pub fn slab(thickness: f64) -> Domain {
        Domain {
            axes: [
                Axis::Open,
                Axis::Open,
                Axis::Wall {
                    lo: 0.0,
                    hi: thickness,
                },
            ],
        }
    }

    /// The periods of the periodic axes (0 for non-periodic ones).
    #[inline]
    pub fn periods(&self) -> [f64; 3] {
        [
            self.axes[0].period().unwrap_or(0.0),
            self.axes[1].period().unwrap_or(0.0),
            self.axes[2].period().unwrap_or(0.0),
        ]
    }
}

/// Applies the minimum image to a displacement component given the period (0 = not periodic).
#[inline(always)]
pub fn minimum_image(d: f64, period: f64) -> f64 {
    // Displacements shorter than half the period (nearly all) are their own image; skipping the
    // division for them gives the same value.
    if period > 0.0 && d.abs() >= 0.5 * period {
        d - period * (d / period).round()
    } else {
        d
    }
}
