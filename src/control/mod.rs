//! The controller: fuzzy antecedents, subsumption and the reward, and the action space
//! every driver shares.

pub mod behaviour;
pub mod fuzzy;
pub mod reward;

/// The action space: a rotation in degrees, controller convention (+ clockwise), within
/// ±this. The environment clamps what it is given to it; the supervisor, the
/// least-squares controller, a saved controller, the C export and the Python spaces
/// take their bound from here.
pub const MAX_ROTATION_DEG: f64 = 45.0;

/// A rotation brought into the action space: clamped to ±[`MAX_ROTATION_DEG`], and 0
/// for a value that is not a number or is infinite.
pub fn clamp_rotation(deg: f64) -> f64 {
    if deg.is_finite() { deg.clamp(-MAX_ROTATION_DEG, MAX_ROTATION_DEG) } else { 0.0 }
}
