//! Reports: `DIR/report.html` (self-contained, inline SVG, no network) and `DIR/report.md`
//! (plots in `DIR/plots/*.svg`), built from `summary.json`'s statistics, the job records (for
//! Monte Carlo convergence) and any kept time histories.
//!
//! The x axis of the plots is the study's speed axis when it has one (else the defect position
//! B, the depth ζ, the bridge mass, or the first numeric axis); every combination of the other
//! axes is a series (e.g. a track class), drawn as its mean with a p05–p95 band.
//!
//! [`doc`]: the document and its two renderers; [`plot`]: SVG line plots; the layout of the
//! plots, the figures and the tables each in their own file; `assemble` builds the document.

mod assemble;
pub mod doc;
mod figures;
mod layout;
pub mod pdf;
pub mod plot;
mod tables;

pub use assemble::*;
#[allow(unused_imports)]
use figures::*;
pub use layout::*;
pub use pdf::{pdf_pages, print_pdf};
pub use plot::{plot_svg, Series};
#[allow(unused_imports)]
use tables::*;
