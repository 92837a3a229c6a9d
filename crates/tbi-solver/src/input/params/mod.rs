//! Resolved parameters: what a [`Case`](crate::input::case::Case) means once every field is checked and every default
//! filled ([`Case::resolve`](crate::input::case::Case::resolve)). Plain data, no `Option`: each field states its unit, its
//! accepted range and where its default comes from. The physics constructors
//! ([`crate::model::Model::new`], and through it the bridge, the train and the track) take these,
//! never the schema.
//!
//! Defaults are the case of the paper implemented by tbi (a 30 m simply supported bridge
//! crossed by five Shinkansen cars after Wu & Yang 2003); `docs/parameters.md` lists every
//! value with its source and marks the ones the paper does not state (assumed).
//!
//! [`defaults`]: every default with its source; the resolved data (re-exported here); the
//! resolvers behind [`Case::resolve`](crate::input::case::Case::resolve).

mod data;
pub mod defaults;
mod resolve;

pub use data::*;
