//! The keys with a few named values, each a serde enum: an unknown value is refused by the
//! parser with the valid ones.

use serde::{Deserialize, Serialize};

/// Defines a configuration value that TOML writes as one of a few strings: a serde enum whose
/// unknown values are rejected with the list of valid ones (serde's "unknown variant `x`,
/// expected one of ..." with the line and column of the value).
macro_rules! choice {
    ($(#[$doc:meta])* $name:ident { $($(#[$vdoc:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vdoc])* #[serde(rename = $text)] $variant),+
        }

        impl $name {
            /// Every value, in the order the documentation lists them.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The value as the configuration file writes it.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

choice! {
    /// `growth.pressure_model`: how the pressure pushes the nodes.
    PressureForm {
        /// CellSim3D's 3 P r_hat along the unit vector from the cell's centre of mass.
        Radial = "radial",
        /// P dV/dx, the paper's P S n_hat.
        Surface = "surface",
        /// 3 P r_hat less its mean over the cell: no net force on any shape.
        RadialBalanced = "radial-balanced",
    }
}

choice! {
    /// `medium.noise`: the random force.
    NoiseKind {
        /// CellSim3D's sigma N(0, 1) per component.
        Gaussian = "gaussian",
        /// Langevin noise, sigma from the temperature and the drag.
        Thermal = "thermal",
        /// No random force.
        None = "none",
    }
}

choice! {
    /// `division.plane`: the orientation of the division plane.
    PlaneChoice {
        /// The plane contains z (daughters side by side in the slab).
        Epithelial = "epithelial",
        /// A uniformly random plane.
        Isotropic = "isotropic",
        /// The plane contains `division.plane_vector`.
        Containing = "containing",
    }
}

choice! {
    /// `domain.AXIS.boundary`: what bounds one axis of the box.
    Boundary {
        /// Unbounded.
        Open = "open",
        /// Walls at `lo` and `hi`.
        Wall = "wall",
        /// Periodic between `lo` and `hi`.
        Periodic = "periodic",
    }
}

choice! {
    /// `layout.kind`: the initial cells.
    LayoutKind {
        /// One cell at `origin`.
        Single = "single",
        /// `count` cells from `origin` along `axis` at `spacing`.
        Line = "line",
        /// `nx` x `ny` cells from `origin` at `spacing`.
        Grid = "grid",
    }
}

choice! {
    /// An axis in the plane of the slab (`layout.axis`, `disorder.axis`).
    PlaneAxis {
        /// The x axis.
        X = "x",
        /// The y axis.
        Y = "y",
    }
}

impl PlaneAxis {
    /// The coordinate index: 0 for x, 1 for y.
    pub fn index(self) -> usize {
        match self {
            PlaneAxis::X => 0,
            PlaneAxis::Y => 1,
        }
    }
}

choice! {
    /// `disorder.placement`: how pins are placed.
    PinPlacement {
        /// No pins.
        None = "none",
        /// Random with a hard core, as in the paper.
        Uniform = "uniform",
        /// Density varying linearly along `disorder.axis`.
        Gradient = "gradient",
    }
}
