//! The solver's integration tests, one binary (the allocation-counting test is apart: it
//! installs a counting global allocator).
//!
//! * `physics` — the model against closed forms, influence lines, FE modes, convergence, limits
//! * `multispan` — series of spans and continuous decks
//! * `batch` — the lane engine against the one-job engine
//! * `car_schema` — every car parameter read, checked, refused and documented where it belongs
//! * `exact_modal` — the exact solver of moving forces against closed forms and Newmark
//! * `signature` — train signatures and the DER estimate against exact passages
//! * `load_models` — LM71 and SW/0 on the influence lines against closed forms
//! * `contact` — the wheel–rail contact laws against Runge–Kutta, limits and convergence
//! * `measured_profile` — a measured rail level against its band, bad records
//! * `track_layer` — the rail on discrete seats against the Winkler beam, moving loads, rest

#[path = "solver/batch.rs"]
mod batch;
#[path = "solver/car_schema.rs"]
mod car_schema;
#[path = "solver/contact.rs"]
mod contact;
#[path = "solver/exact_modal.rs"]
mod exact_modal;
#[path = "solver/load_models.rs"]
mod load_models;
#[path = "solver/measured_profile.rs"]
mod measured_profile;
#[path = "solver/multispan.rs"]
mod multispan;
#[path = "solver/physics/mod.rs"]
mod physics;
#[path = "solver/signature.rs"]
mod signature;
#[path = "solver/track_layer.rs"]
mod track_layer;
