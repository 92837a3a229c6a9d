//! The study runner's integration tests, one binary: the `tbi` commands end to end.
//!
//! * `cli`, `simulate_cli` — exit codes, messages naming the field, resume, determinism
//! * `uncertainty` — random parameters, adaptive rounds, Sobol indices
//! * `en1991` — the EN 1991-2 study and sheet
//! * `screen` — the two-stage network screen and its catalogues
//! * `report`, `browser` — the report's document and its rendering in headless Chromium
//! * `slurm` — shards on a real single-node Slurm cluster (`scripts/slurm-test.sh`)
//! * `repo` — the layering of the crates, no import cycle, no path outside the repository

#[path = "common/mod.rs"]
mod common;

#[path = "study/browser.rs"]
mod browser;
#[path = "study/cli.rs"]
mod cli;
#[path = "study/en1991.rs"]
mod en1991;
#[path = "study/repo.rs"]
mod repo;
#[path = "study/report.rs"]
mod report;
#[path = "study/screen.rs"]
mod screen;
#[path = "study/simulate_cli.rs"]
mod simulate_cli;
#[path = "study/slurm.rs"]
mod slurm;
#[path = "study/uncertainty.rs"]
mod uncertainty;
