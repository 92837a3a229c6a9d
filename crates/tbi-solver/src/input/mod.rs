//! What the user writes and what it resolves to: the case schema ([`case`]), the resolved
//! parameters with their defaults, ranges and resolvers ([`params`]), and the train library
//! ([`trains`]). Nothing here integrates anything.

mod car_schema;
pub mod case;
pub mod params;
pub mod trains;
