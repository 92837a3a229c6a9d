//! Responses of one passage: peaks (the summary) and, on request, time histories.
//!
//! * Per span: mid-span deflection w(a + L/2) = Σ φ_j q_j (positive down) and acceleration;
//!   deck acceleration, max |ẅ| over `deck_points` interior points of the span, with all
//!   modes and with the modes up to the EN 1990 A2.4.4.2.1 cutoff (max(30 Hz, 1.5 f₁, f₃) by
//!   default); the rotations at its two supports θ = Σ φ_j′ q_j.
//! * DAF of a span = max_t of its mid-span deflection / max over train positions of the
//!   static one under the same axle loads, with the same modes (paper Eq. 25; → 1 as v → 0).
//!   The top-level DAF, deflection and deck accelerations are the maxima over the spans.
//! * Per car: body bounce z₀ and pitch θ₀, their accelerations and peaks. The peaks are taken
//!   over the car's time on the bridge (from its first axle entering the span to its last axle
//!   leaving it), the window of the comfort r.m.s. values too; the peak acceleration over the
//!   whole run (approach and tail included) is reported apart (`…_whole_run_…`).
//! * Contact forces N_k = R_k − m_w z̈_w + k₁(e_kᵀx − z_w) + c₁(e_kᵀẋ − ż_w), their minimum and
//!   whether any went below zero (the model assumes permanent contact).

//!
//! [`summary`]: the types a passage reports; [`recorder`]: the one-job recorder; [`peaks`]:
//! the same peak updates on four lanes (the batched integration). The two observers sit side
//! by side and each names the other.

pub(crate) mod forces;
pub mod peaks;
pub mod recorder;
pub mod summary;

pub(crate) use peaks::PeaksLanes;
pub(crate) use recorder::Strided;
pub use recorder::{contact_forces_from_state, Recorder};
pub use summary::{CarPeaks, ForcePeak, History, RunningSafety, SpanPeaks, Summary, TrackPeaks};
