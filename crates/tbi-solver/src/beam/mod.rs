//! Beam theory shared by input resolution and the model: a prismatic span, exact modes of a
//! beam continuous over its supports, and the finite-element reference.

pub mod continuous;
pub mod fe_beam;
pub mod span;
