//! The parameters of the force field.

/// A parameter out of its range: which, its value, and what would be valid. Returned by
/// [`ForceParams::validate`] and by the integrator's `StepParams::validate`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name} = {value}: {expected}")]
pub struct ParamError {
    /// The parameter (the field of [`ForceParams`], or of the integrator's `StepParams`).
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What would be valid.
    pub expected: &'static str,
}

impl ParamError {
    /// Every value finite and greater than 0, or the error naming the first that is not.
    pub fn require_positive(values: &[(&'static str, f64)]) -> Result<(), ParamError> {
        Self::require(
            values,
            |v| v > 0.0,
            "must be a finite number greater than 0",
        )
    }

    /// Every value finite and at least 0, or the error naming the first that is not.
    pub fn require_non_negative(values: &[(&'static str, f64)]) -> Result<(), ParamError> {
        Self::require(
            values,
            |v| v >= 0.0,
            "must be a finite number of at least 0",
        )
    }

    fn require(
        values: &[(&'static str, f64)],
        ok: impl Fn(f64) -> bool,
        expected: &'static str,
    ) -> Result<(), ParamError> {
        match values.iter().find(|(_, v)| !(v.is_finite() && ok(*v))) {
            Some(&(name, value)) => Err(ParamError {
                name,
                value,
                expected,
            }),
            None => Ok(()),
        }
    }
}

/// Which pressure model drives growth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PressureModel {
    /// CellSim3D's `3 P r_hat` from the centre of mass (the default).
    #[default]
    Radial,
    /// `P dV/dx_i`, the paper's `P S n_hat`.
    Surface,
    /// CellSim3D's `3 P r_hat` less its mean over the cell's nodes, so that the pressure exerts
    /// no net force on a cell whatever its shape (an alternative, never the default).
    RadialBalanced,
}

/// All parameters of the force field, in simulation units, with the paper's values as default
/// (weak adhesion).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceParams {
    /// k_B, bond stiffness (strain form). Paper: 1000.
    pub bond_stiffness: f64,
    /// k_theta, angle stiffness. Paper/CellSim3D: 1000.
    pub angle_stiffness: f64,
    /// Regularisation under the square root of the angle gradient. CellSim3D: 1e-3.
    pub angle_epsilon: f64,
    /// Clamp of cos(theta). CellSim3D: 0.995.
    pub angle_clamp: f64,
    /// Pressure model.
    pub pressure_model: PressureModel,
    /// Factor of the radial pressure force. CellSim3D: 3.
    pub pressure_factor: f64,
    /// k_A, adhesion stiffness. Paper: 10 (weak) or 2000 (strong).
    pub attraction_stiffness: f64,
    /// r_A, adhesion range and contact cutoff. Paper: 0.3.
    pub attraction_range: f64,
    /// k_R, repulsion stiffness. Paper: 1e5.
    pub repulsion_stiffness: f64,
    /// r_R, repulsion range. Paper: 0.2.
    pub repulsion_range: f64,
    /// gamma_int, internal damping. Paper: 100.
    pub internal_damping: f64,
    /// gamma_ext, inter-membrane friction. Paper: 1.
    pub membrane_friction: f64,
    /// gamma_m, medium drag. Paper: 0.4.
    pub medium_drag: f64,
    /// Wall stiffness. CellSim3D: 100 E = 1e5.
    pub wall_stiffness: f64,
    /// Wall range. CellSim3D: 0.01.
    pub wall_threshold: f64,
}

impl Default for ForceParams {
    fn default() -> Self {
        ForceParams {
            bond_stiffness: 1000.0,
            angle_stiffness: 1000.0,
            angle_epsilon: 1e-3,
            angle_clamp: 0.995,
            pressure_model: PressureModel::Radial,
            pressure_factor: 3.0,
            attraction_stiffness: 10.0,
            attraction_range: 0.3,
            repulsion_stiffness: 1e5,
            repulsion_range: 0.2,
            internal_damping: 100.0,
            membrane_friction: 1.0,
            medium_drag: 0.4,
            wall_stiffness: 1e5,
            wall_threshold: 0.01,
        }
    }
}

impl ForceParams {
    /// Checks every parameter: stiffnesses, coefficients and the angle regularisation finite and
    /// at least 0; ranges, and the bond stiffness, finite and greater than 0; the angle clamp in
    /// (0, 1].
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::require_positive(&[
            ("bond_stiffness", self.bond_stiffness),
            ("attraction_range", self.attraction_range),
            ("repulsion_range", self.repulsion_range),
        ])?;
        ParamError::require_non_negative(&[
            ("angle_stiffness", self.angle_stiffness),
            ("angle_epsilon", self.angle_epsilon),
            ("pressure_factor", self.pressure_factor),
            ("attraction_stiffness", self.attraction_stiffness),
            ("repulsion_stiffness", self.repulsion_stiffness),
            ("internal_damping", self.internal_damping),
            ("membrane_friction", self.membrane_friction),
            ("medium_drag", self.medium_drag),
            ("wall_stiffness", self.wall_stiffness),
            ("wall_threshold", self.wall_threshold),
        ])?;
        if !(self.angle_clamp > 0.0 && self.angle_clamp <= 1.0) {
            return Err(ParamError {
                name: "angle_clamp",
                value: self.angle_clamp,
                expected: "must be in (0, 1]",
            });
        }
        Ok(())
    }
}

/// The parameters of a cell type that differ between the types of a colony (CellSim3D's second
/// cell type, and its soft cells): the size of the rest shape, the bond stiffness, and the two
/// friction coefficients a node takes from its own cell. Every other parameter of
/// [`ForceParams`] is shared by all types; a pair's contact force and friction use the
/// parameters of the cell whose node it acts on, never the partner's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellTypeParams {
    /// σ, the scale of the rest shape: rest bond lengths σ R0, the same rest angles.
    pub size: f64,
    /// k_B of the type's bonds.
    pub bond_stiffness: f64,
    /// gamma_m of the type's nodes.
    pub medium_drag: f64,
    /// gamma_ext of the type's nodes.
    pub membrane_friction: f64,
}

impl CellTypeParams {
    /// The parameters of type 0: those of `params` at the mesh's own size.
    pub fn of(params: &ForceParams) -> CellTypeParams {
        CellTypeParams {
            size: 1.0,
            bond_stiffness: params.bond_stiffness,
            medium_drag: params.medium_drag,
            membrane_friction: params.membrane_friction,
        }
    }

    /// Checks the size and the bond stiffness (finite, greater than 0) and the coefficients
    /// (finite, at least 0).
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::require_positive(&[
            ("size", self.size),
            ("bond_stiffness", self.bond_stiffness),
        ])?;
        ParamError::require_non_negative(&[
            ("medium_drag", self.medium_drag),
            ("membrane_friction", self.membrane_friction),
        ])
    }
}
