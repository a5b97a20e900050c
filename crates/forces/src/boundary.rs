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

/// Lees–Edwards shear of a domain periodic along x and y: the gradient is along x, the flow
/// along y. The image of the box one period up in x (at `x + L_x`) is shifted by `offset`
/// along y and moves at `velocity` along y; a node reached across the x faces `m` periods
/// away is seen at `y + m offset` with the y velocity `v_y + m velocity`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shear {
    /// The y offset of the image at `x + L_x`, reduced to `[0, L_y)`: `γ̇ L_x t` modulo `L_y`.
    pub offset: f64,
    /// The y velocity of the image at `x + L_x` relative to the box: `γ̇ L_x`.
    pub velocity: f64,
}

impl Shear {
    /// The shear at rate `rate` (per time unit) at time `t` in `domain`, or `None` where the
    /// rate is 0 or the domain is not periodic along both x and y.
    ///
    /// The offset is computed afresh from the time, `γ̇ L_x t` reduced modulo `L_y`, so that it
    /// never accumulates rounding and is the same on a resumed run.
    pub fn at(rate: f64, domain: &Domain, t: f64) -> Option<Shear> {
        let (Some(lx), Some(ly)) = (domain.axes[0].period(), domain.axes[1].period()) else {
            return None;
        };
        if rate == 0.0 {
            return None;
        }
        let velocity = rate * lx;
        let mut offset = (velocity * t).rem_euclid(ly);
        // The remainder of a small negative value can round up to the period itself; -0 (a
        // negative rate at t = 0) is written as 0.
        if offset >= ly || offset == 0.0 {
            offset = 0.0;
        }
        Some(Shear { offset, velocity })
    }
}

/// The number of periods `m` a displacement `dx` along an axis of period `period` (0 = not
/// periodic) spans to its nearest image: `dx - m period` is the minimum image
/// ([`minimum_image`] to the bit).
#[inline(always)]
pub fn image_periods(dx: f64, period: f64) -> f64 {
    if period > 0.0 && dx.abs() >= 0.5 * period {
        (dx / period).round()
    } else {
        0.0
    }
}

/// The minimum image of the displacement `d` between two points of a domain with the periods
/// `periods` (0 = not periodic) and the Lees–Edwards offset `offset` (0 = none): the x
/// component is wrapped by the `m` periods of [`image_periods`], the y component shifted by
/// `m offset` (the y of the partner's image), then both y and z take the minimum image. With
/// `offset = 0` it is [`minimum_image`] per axis, to the bit.
#[inline(always)]
pub fn sheared_image(d: [f64; 3], periods: [f64; 3], offset: f64) -> [f64; 3] {
    let m = image_periods(d[0], periods[0]);
    let dx = d[0] - m * periods[0];
    let dy = if m != 0.0 { d[1] - m * offset } else { d[1] };
    [
        dx,
        minimum_image(dy, periods[1]),
        minimum_image(d[2], periods[2]),
    ]
}
