//! The physical model built from resolved parameters: the modal bridge ([`bridge`]), the
//! train ([`vehicle`]), the rail profile ([`track`]), the assembled [`Model`], the moving
//! contact geometry ([`kinematics`]) and the static reference ([`statics`]).

pub mod bridge;
pub mod contact;
pub mod kinematics;
pub mod statics;
mod system;
pub mod track;
pub mod track_layer;
pub mod vehicle;

pub use system::{critical_speeds, Model};
