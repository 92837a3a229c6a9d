//! Static reference of the DAF: the largest mid-span deflection of each span under the train's
//! static axle loads over all train positions, with the same modes as the dynamics (paper
//! Eq. 25): the modal influence line
//!
//! w_s(a; X) = Σ_k R_k Σ_j φ_j(a) φ_j(X − o_k) / (M_j ω_j²), a the span's middle. The sum is
//! piecewise smooth in the front-axle position X, with kinks only where an axle crosses a
//! support (convex on a simply supported span; an axle entering a neighbouring span of a
//! continuous beam lifts the span, a concave kink), so a scan at ≤ 0.25 m brackets the
//! maximum and golden-section refinement finds it.

use crate::model::kinematics::dot;
use crate::model::Model;

/// Static deflection \[m\] at the point of `coef` (φ_j(a)/(M_j ω_j²)) with the front axle at
/// `x_front_m`, using `buf` (3n) as scratch.
pub fn static_midspan(model: &Model, x_front_m: f64, coef: &[f64], buf: &mut [f64]) -> f64 {
    let br = &model.bridge;
    let l = br.length_m;
    let n = br.modes();
    let mut w = 0.0;
    for wh in &model.train.wheels {
        let x = x_front_m - wh.offset_m;
        if x > 0.0 && x < l {
            if br.is_single_span() {
                br.shapes(x, &mut buf[..n]);
            } else {
                let (p, rest) = buf.split_at_mut(n);
                let (d, dd) = rest.split_at_mut(n);
                br.shapes3(x, p, d, dd);
            }
            w += wh.static_load_n * dot(coef, &buf[..n]);
        }
    }
    w
}

/// Per span: the largest static mid-span deflection \[m\].
pub fn static_max_midspans(model: &Model) -> Vec<f64> {
    (0..model.bridge.spans.len())
        .map(|s| static_max_midspan_of(model, s).0)
        .collect()
}

/// (max static mid-span deflection of the first span \[m\], front-axle position \[m\]).
pub fn static_max_midspan(model: &Model) -> (f64, f64) {
    static_max_midspan_of(model, 0)
}

/// (max static mid-span deflection of span `s` \[m\], front-axle position where it occurs \[m\]).
pub fn static_max_midspan_of(model: &Model, s: usize) -> (f64, f64) {
    let br = &model.bridge;
    let n = br.modes();
    let mut coef = vec![0.0; n];
    br.shapes(br.spans[s].midspan_m(), &mut coef);
    for (j, c) in coef.iter_mut().enumerate() {
        *c /= br.modal_mass_kg[j] * br.omega[j] * br.omega[j];
    }
    let mut buf = vec![0.0; 3 * n];
    let total = br.length_m + model.train.length_m();
    let cells = ((total / 0.25).ceil() as usize).max(8);
    let h = total / cells as f64;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for i in 0..=cells {
        let x = i as f64 * h;
        let w = static_midspan(model, x, &coef, &mut buf);
        if w > best.0 {
            best = (w, x);
        }
    }
    // golden-section refinement on [x* − h, x* + h]
    let (mut a, mut b) = (best.1 - h, best.1 + h);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let mut fc = static_midspan(model, c, &coef, &mut buf);
    let mut fd = static_midspan(model, d, &coef, &mut buf);
    for _ in 0..60 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = static_midspan(model, c, &coef, &mut buf);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = static_midspan(model, d, &coef, &mut buf);
        }
    }
    let xm = 0.5 * (a + b);
    let wm = static_midspan(model, xm, &coef, &mut buf);
    if wm > best.0 {
        (wm, xm)
    } else {
        best
    }
}
