//! Static reference of the DAF: the largest mid-span deflection of each span under the train's
//! static axle loads over all train positions, with the same modes as the dynamics (paper
//! Eq. 25): the modal influence line
//!
//! w_s(a; X) = Σ_k R_k Σ_j φ_j(a) φ_j(X − o_k) / (M_j ω_j²), a the span's middle. The sum is
//! piecewise smooth in the front-axle position X, with kinks only where an axle crosses a
//! support (convex on a simply supported span; an axle entering a neighbouring span of a
//! continuous beam lifts the span, a concave kink), so a scan at ≤ 0.25 m brackets the
//! maximum and golden-section refinement finds it.

use nalgebra::DVector;

use crate::beam::fe_beam::BeamFe;
use crate::beam::span::Continuity;
use crate::beam::span::Span;
use crate::model::bridge::Bridge;
use crate::model::kinematics::dot;
use crate::model::Model;

/// An output whose exact static value [`InfluenceLines`] give: the displacement outputs of the
/// recorder (deflections, end rotations) and the force outputs of the EN 1991-2 checks
/// (bending moments, shears next to the supports, support reactions). Signs: loads and
/// deflections positive downward, sagging moments positive, the shear V = dM/dx, reactions
/// positive upward.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaticOutput {
    /// The deflection at the middle of span `span`.
    Deflection { span: usize },
    /// The rotation over the span's left support.
    LeftRotation { span: usize },
    /// The rotation over the span's right support.
    RightRotation { span: usize },
    /// The bending moment at the middle of span `span`.
    MidspanMoment { span: usize },
    /// The bending moment over support `support` (0 … spans, from the left end); zero at a
    /// hinge (the end supports, every support of a series of simply supported spans).
    SupportMoment { support: usize },
    /// The shear just inside the left end of span `span`.
    LeftShear { span: usize },
    /// The shear just inside the right end of span `span`.
    RightShear { span: usize },
    /// The reaction of support `support` (0 … spans; over a pier between two simply supported
    /// spans, both spans' bearings together).
    Reaction { support: usize },
    /// The bending moment at `bridge.sections_m[section]`.
    SectionMoment { section: usize },
    /// The shear just right of `bridge.sections_m[section]`.
    SectionShear { section: usize },
}

/// A quantity of the checks: an output of the bridge with its id, label and unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Stable id: `deflection_span1`, `bending_moment_span1`, `bending_moment_support2`,
    /// `shear_span1_left`, `shear_span1_right`, `rotation_span1_left`, `rotation_span1_right`,
    /// `reaction_support1` (spans and supports counted from 1 at the bridge's left end).
    pub id: String,
    pub label: String,
    pub unit: &'static str,
    pub output: StaticOutput,
    /// The span whose length the quantity is judged against (None: a support).
    pub span: Option<usize>,
}

/// Every quantity of a bridge: per span the mid-span deflection and moment, the shears next
/// to its supports and its end rotations; per support its reaction, and over the interior
/// supports of a continuous deck the support moment.
pub fn quantities(br: &Bridge) -> Vec<Quantity> {
    let mut q = Vec::new();
    let n = br.spans.len();
    let mut push = |id: String, label: String, unit, output, span| {
        q.push(Quantity {
            id,
            label,
            unit,
            output,
            span,
        })
    };
    for s in 0..n {
        let k = s + 1;
        push(
            format!("deflection_span{k}"),
            format!("deflection, mid-span {k}"),
            "m",
            StaticOutput::Deflection { span: s },
            Some(s),
        );
        push(
            format!("bending_moment_span{k}"),
            format!("bending moment, mid-span {k}"),
            "N·m",
            StaticOutput::MidspanMoment { span: s },
            Some(s),
        );
        push(
            format!("shear_span{k}_left"),
            format!("shear, span {k} at its left support"),
            "N",
            StaticOutput::LeftShear { span: s },
            Some(s),
        );
        push(
            format!("shear_span{k}_right"),
            format!("shear, span {k} at its right support"),
            "N",
            StaticOutput::RightShear { span: s },
            Some(s),
        );
        push(
            format!("rotation_span{k}_left"),
            format!("end rotation, span {k} left"),
            "rad",
            StaticOutput::LeftRotation { span: s },
            Some(s),
        );
        push(
            format!("rotation_span{k}_right"),
            format!("end rotation, span {k} right"),
            "rad",
            StaticOutput::RightRotation { span: s },
            Some(s),
        );
    }
    for (i, &x) in br.sections_m.iter().enumerate() {
        let span = Some(br.span_at(x));
        push(
            format!("bending_moment_section{}", i + 1),
            format!("bending moment, section {} (x = {x:.3} m)", i + 1),
            "N·m",
            StaticOutput::SectionMoment { section: i },
            span,
        );
        push(
            format!("shear_section{}", i + 1),
            format!("shear, section {} (x = {x:.3} m, just right of it)", i + 1),
            "N",
            StaticOutput::SectionShear { section: i },
            span,
        );
    }
    for j in 0..=n {
        push(
            format!("reaction_support{}", j + 1),
            format!("reaction, support {}", j + 1),
            "N",
            StaticOutput::Reaction { support: j },
            None,
        );
        if j > 0 && j < n && br.continuity == Continuity::Continuous {
            push(
                format!("bending_moment_support{}", j + 1),
                format!("bending moment, support {}", j + 1),
                "N·m",
                StaticOutput::SupportMoment { support: j },
                None,
            );
        }
    }
    q
}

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
    max_over_positions(model, |x| static_midspan(model, x, &coef, &mut buf))
}

/// (max of `w` over the front-axle positions from the bridge's start to the last axle's
/// leaving it, the position) \[m\]: a scan at ≤ 0.25 m, then golden-section refinement.
fn max_over_positions(model: &Model, mut w: impl FnMut(f64) -> f64) -> (f64, f64) {
    let total = model.bridge.length_m + model.train.length_m();
    let cells = ((total / 0.25).ceil() as usize).max(8);
    let h = total / cells as f64;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for i in 0..=cells {
        let x = i as f64 * h;
        let w = w(x);
        if w > best.0 {
            best = (w, x);
        }
    }
    // golden-section refinement on [x* − h, x* + h]
    let (mut a, mut b) = (best.1 - h, best.1 + h);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let mut fc = w(c);
    let mut fd = w(d);
    for _ in 0..60 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = w(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = w(d);
        }
    }
    let xm = 0.5 * (a + b);
    let wm = w(xm);
    if wm > best.0 {
        (wm, xm)
    } else {
        best
    }
}

/// Exact Euler–Bernoulli influence lines of the outputs of any bridge: for each output, the
/// nodal vector of the beam's static response to the output's dual load (a unit force at the
/// point, a unit moment at the support; for an end force, its form on the element's end
/// displacements), read at the load's position (Maxwell–Betti), plus for an end force the
/// clamped-element end force of a load inside the element it is read in. Each line is a cubic
/// per element (two elements per span), exact to round-off.
pub struct InfluenceLines {
    /// The element ends \[m\] (the nodes of the beam).
    nodes_m: Vec<f64>,
    /// Per output, per element: the cubic c₀ + c₁ξ + c₂ξ² + c₃ξ³ in ξ = x − x_e (the Hermite
    /// interpolation of the output's nodal vector, expanded once).
    cubics: Vec<Vec<[f64; 4]>>,
}

impl InfluenceLines {
    /// The influence lines of `outputs` on `br`.
    pub fn new(br: &Bridge, outputs: &[StaticOutput]) -> InfluenceLines {
        let spans: Vec<Span> = br
            .spans
            .iter()
            .map(|s| Span {
                length_m: s.length_m,
                flexural_rigidity_n_m2: s.ei_n_m2,
                mass_per_length_kg_m: s.mass_per_length_kg_m,
            })
            .collect();
        // two elements per span: the mid-span a node; Hermite elements are nodally exact for
        // nodal loads and exact between the nodes for an unloaded element (a cubic)
        // with sections: a node at each (and still at every mid-span)
        let per_span = 2;
        let beam = if br.sections_m.is_empty() {
            BeamFe::new(&spans, br.continuity, per_span)
        } else {
            let cuts: Vec<Vec<f64>> = br
                .spans
                .iter()
                .map(|s| {
                    let mut c: Vec<f64> = br
                        .sections_m
                        .iter()
                        .map(|&x| x - s.start_m)
                        .filter(|&x| x > 0.0 && x < s.length_m)
                        .collect();
                    c.push(s.length_m / per_span as f64);
                    c.sort_by(f64::total_cmp);
                    c.dedup();
                    c
                })
                .collect();
            BeamFe::with_cuts(&spans, br.continuity, &cuts)
        };
        let k = beam
            .stiffness
            .clone()
            .cholesky()
            .expect("a supported beam is stiff");
        let spans_n = br.spans.len();
        let ei_of = |e: usize| br.spans[beam.element_span[e]].ei_n_m2;
        let lines = outputs
            .iter()
            .map(|o| {
                // the output as a linear form on the element end displacements (its dual
                // load), plus what a load inside one of the elements used adds to it
                let mut rows: Vec<(usize, [f64; 4])> = Vec::new();
                let mut local: Vec<(usize, Local)> = Vec::new();
                let mut unit = |e: usize, k: usize| {
                    let mut r = [0.0; 4];
                    r[k] = 1.0;
                    rows.push((e, r));
                };
                // the first and last element of a span, the element starting at x
                let first = |span: usize| {
                    beam.element_span
                        .iter()
                        .position(|&s| s == span)
                        .expect("a span has elements")
                };
                let last = |span: usize| {
                    beam.element_span
                        .iter()
                        .rposition(|&s| s == span)
                        .expect("a span has elements")
                };
                // (the node nearest x: the mesh adds the spans' lengths in its own order)
                let starting_at = |x: f64| {
                    beam.x_m
                        .iter()
                        .position(|&n| (n - x).abs() <= 1e-9 * (1.0 + x.abs()))
                        .expect("a node at every section and mid-span")
                };
                let section_node = |i: usize| br.sections_m[i];
                match *o {
                    StaticOutput::Deflection { span } => unit(first(span), 2),
                    StaticOutput::LeftRotation { span } => unit(first(span), 1),
                    StaticOutput::RightRotation { span } => unit(last(span), 3),
                    StaticOutput::MidspanMoment { span } => {
                        let e = starting_at(
                            beam.x_m[first(span)] + br.spans[span].length_m / per_span as f64,
                        );
                        rows.push((e, end_moment_left(beam.element_length_m[e], ei_of(e))));
                        local.push((e, Local::MomentLeft));
                    }
                    StaticOutput::SupportMoment { support } => {
                        assert!(support <= spans_n, "support {support} of {spans_n} spans");
                        if support > 0
                            && support < spans_n
                            && br.continuity == Continuity::Continuous
                        {
                            let e = first(support);
                            rows.push((e, end_moment_left(beam.element_length_m[e], ei_of(e))));
                            local.push((e, Local::MomentLeft));
                        }
                    }
                    StaticOutput::LeftShear { span } => {
                        let e = first(span);
                        rows.push((e, end_shear(beam.element_length_m[e], ei_of(e), 1.0)));
                        local.push((e, Local::ShearLeft));
                    }
                    StaticOutput::RightShear { span } => {
                        let e = last(span);
                        rows.push((e, end_shear(beam.element_length_m[e], ei_of(e), 1.0)));
                        local.push((e, Local::ShearRight));
                    }
                    StaticOutput::SectionMoment { section } => {
                        let e = starting_at(section_node(section));
                        rows.push((e, end_moment_left(beam.element_length_m[e], ei_of(e))));
                        local.push((e, Local::MomentLeft));
                    }
                    StaticOutput::SectionShear { section } => {
                        let e = starting_at(section_node(section));
                        rows.push((e, end_shear(beam.element_length_m[e], ei_of(e), 1.0)));
                        local.push((e, Local::ShearLeft));
                    }
                    StaticOutput::Reaction { support } => {
                        assert!(support <= spans_n, "support {support} of {spans_n} spans");
                        // R = V just right of the support − V just left of it
                        if support < spans_n {
                            let e = first(support);
                            rows.push((e, end_shear(beam.element_length_m[e], ei_of(e), 1.0)));
                            local.push((e, Local::ShearLeft));
                        }
                        if support > 0 {
                            let e = last(support - 1);
                            rows.push((e, end_shear(beam.element_length_m[e], ei_of(e), -1.0)));
                            local.push((e, Local::NegShearRight));
                        }
                    }
                }
                let mut f = DVector::zeros(beam.dofs());
                for (e, r) in &rows {
                    for (d, c) in beam.element_dofs[*e].iter().zip(r) {
                        if let Some(i) = d {
                            f[*i] += c;
                        }
                    }
                }
                let u = k.solve(&f);
                let value = |d: Option<usize>| d.map_or(0.0, |i| u[i]);
                let mut cubics: Vec<[f64; 4]> = beam
                    .element_dofs
                    .iter()
                    .zip(&beam.element_length_m)
                    .map(|(dofs, &h)| {
                        let [w1, t1, w2, t2] = dofs.map(value);
                        [
                            w1,
                            t1,
                            (-3.0 * w1 - 2.0 * h * t1 + 3.0 * w2 - h * t2) / (h * h),
                            (2.0 * w1 + h * t1 - 2.0 * w2 + h * t2) / (h * h * h),
                        ]
                    })
                    .collect();
                for (e, l) in local {
                    let add = l.cubic(beam.element_length_m[e]);
                    for (c, a) in cubics[e].iter_mut().zip(add) {
                        *c += a;
                    }
                }
                cubics
            })
            .collect();
        InfluenceLines {
            nodes_m: beam.x_m,
            cubics: lines,
        }
    }

    /// The element holding x (on a node, the left one) and ξ = x − x_e, or None off the beam.
    #[inline]
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let last = *self.nodes_m.last()?;
        if !(0.0..=last).contains(&x) {
            return None;
        }
        let e = self.nodes_m.partition_point(|&n| n < x).saturating_sub(1);
        let e = e.min(self.nodes_m.len() - 2);
        Some((e, x - self.nodes_m[e]))
    }

    /// The exact static value of every output under the loads (position, force) on the bridge.
    pub fn eval(&self, loads: &[(f64, f64)], out: &mut [f64]) {
        out.fill(0.0);
        for &(x, p) in loads {
            let Some((e, xi)) = self.locate(x) else {
                continue;
            };
            for (o, cubic) in out.iter_mut().zip(&self.cubics) {
                let c = &cubic[e];
                *o += p * (c[0] + xi * (c[1] + xi * (c[2] + xi * c[3])));
            }
        }
    }

    /// The pieces of output `i`'s line: (x₀, x₁, the cubic in ξ = x − x₀) per element.
    pub fn pieces(&self, i: usize) -> impl Iterator<Item = (f64, f64, [f64; 4])> + '_ {
        self.nodes_m
            .windows(2)
            .zip(&self.cubics[i])
            .map(|(n, c)| (n[0], n[1], *c))
    }

    /// The bridge's length \[m\] (every line is zero off \[0, length\]).
    pub fn length_m(&self) -> f64 {
        *self.nodes_m.last().expect("a node")
    }

    /// Output `i`'s influence ordinate at `x` \[m/N, rad/N, m (moments), - (shears,
    /// reactions)\] (zero off the bridge).
    pub fn at(&self, i: usize, x: f64) -> f64 {
        self.locate(x).map_or(0.0, |(e, xi)| {
            let c = &self.cubics[i][e];
            c[0] + xi * (c[1] + xi * (c[2] + xi * c[3]))
        })
    }
}

/// The exact static value of one output under a whole train as a function of the front axle's
/// position s: Σ_k P_k η(s − d_k) over the axles (offset d_k behind the front, load P_k). It is
/// a cubic in s between two breakpoints — an axle on a node of the line (a support, a
/// mid-span, a section) — so it is kept as one cubic per piece, in σ = s − s_b from the piece's
/// start: evaluated in a few operations wherever the train is, differentiated exactly, and
/// maximised exactly (the ends of each piece and the roots of its derivative).
#[derive(Debug, Clone)]
pub struct StaticTrace {
    /// The pieces' starts s_b \[m\], ascending; before the first no axle is on the bridge, and
    /// the last piece (none on it) is zero.
    starts_m: Vec<f64>,
    /// Per piece: the cubic c₀ + c₁σ + c₂σ² + c₃σ³.
    cubics: Vec<[f64; 4]>,
}

/// Where a walk along a [`StaticTrace`] stands: its piece (None before the first), the piece's
/// bounds and cubic.
#[derive(Debug, Clone, Copy, Default)]
pub struct TraceCursor {
    piece: Option<usize>,
    start_m: f64,
    end_m: f64,
    cubic: [f64; 4],
}

impl StaticTrace {
    /// Output `i` of `lines` under the axles (offset behind the front \[m\], load \[N\]).
    pub fn new(lines: &InfluenceLines, i: usize, axles: &[(f64, f64)]) -> StaticTrace {
        let mut by_offset: Vec<(f64, f64)> = axles.to_vec();
        by_offset.sort_by(|a, b| a.0.total_cmp(&b.0));
        let length = lines.length_m();
        let mut starts: Vec<f64> = by_offset
            .iter()
            .flat_map(|&(d, _)| lines.nodes_m.iter().map(move |&x| x + d))
            .collect();
        starts.sort_by(f64::total_cmp);
        starts.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * length.max(1.0));
        let cubics = starts
            .iter()
            .enumerate()
            .map(|(b, &s0)| {
                let Some(&s1) = starts.get(b + 1) else {
                    return [0.0; 4];
                };
                // the axles on the bridge inside the piece: 0 < s − d < length
                let mid = 0.5 * (s0 + s1);
                let first = by_offset.partition_point(|&(d, _)| d <= mid - length);
                let mut c = [0.0; 4];
                for &(d, p) in by_offset[first..].iter().take_while(|&&(d, _)| d < mid) {
                    let Some((e, _)) = lines.locate(mid - d) else {
                        continue;
                    };
                    let k = &lines.cubics[i][e];
                    // ξ = ξ₀ + σ from the element's start
                    let x0 = s0 - d - lines.nodes_m[e];
                    c[0] += p * (k[0] + x0 * (k[1] + x0 * (k[2] + x0 * k[3])));
                    c[1] += p * (k[1] + x0 * (2.0 * k[2] + 3.0 * x0 * k[3]));
                    c[2] += p * (k[2] + 3.0 * x0 * k[3]);
                    c[3] += p * k[3];
                }
                c
            })
            .collect();
        StaticTrace {
            starts_m: starts,
            cubics,
        }
    }

    /// The trace of the output negated (its largest is the output's smallest, negated).
    pub fn negated(&self) -> StaticTrace {
        StaticTrace {
            starts_m: self.starts_m.clone(),
            cubics: self.cubics.iter().map(|c| c.map(|x| -x)).collect(),
        }
    }

    /// A cursor before the trace's first piece, for [`StaticTrace::value_along`].
    pub fn cursor(&self) -> TraceCursor {
        TraceCursor {
            piece: None,
            start_m: f64::NEG_INFINITY,
            end_m: self.starts_m.first().copied().unwrap_or(f64::INFINITY),
            cubic: [0.0; 4],
        }
    }

    /// The value at s as [`StaticTrace::value`] of the piece holding s, the cursor moved there
    /// (forward from where it stands; a walk along increasing s costs a comparison a call).
    #[inline(always)]
    pub fn value_along(&self, cur: &mut TraceCursor, s: f64) -> f64 {
        if !(s < cur.end_m && s >= cur.start_m) {
            self.seek(cur, s);
        }
        let (c, x) = (&cur.cubic, s - cur.start_m);
        match cur.piece {
            Some(_) => c[0] + x * (c[1] + x * (c[2] + x * c[3])),
            None => 0.0,
        }
    }

    /// The limit just after s, where s is a breakpoint to rounding (an axle on a node at a
    /// crossing): the piece holding s + `tol` (the one the train enters), evaluated at s.
    #[inline]
    pub fn value_after(&self, cur: &mut TraceCursor, s: f64, tol: f64) -> f64 {
        self.value_along(cur, s + tol);
        let (c, x) = (&cur.cubic, s - cur.start_m);
        match cur.piece {
            Some(_) => c[0] + x * (c[1] + x * (c[2] + x * c[3])),
            None => 0.0,
        }
    }

    /// The cursor moved to the piece holding s.
    #[cold]
    fn seek(&self, cur: &mut TraceCursor, s: f64) {
        let mut b = match cur.piece {
            Some(b) if self.starts_m[b] <= s => b,
            _ => {
                *cur = self.cursor();
                if self.starts_m.first().is_none_or(|&s0| s < s0) {
                    return;
                }
                0
            }
        };
        while b + 1 < self.starts_m.len() && self.starts_m[b + 1] <= s {
            b += 1;
        }
        *cur = TraceCursor {
            piece: Some(b),
            start_m: self.starts_m[b],
            end_m: self.starts_m.get(b + 1).copied().unwrap_or(f64::INFINITY),
            cubic: self.cubics[b],
        };
    }

    /// The piece holding s, or None before the first.
    pub fn piece(&self, s: f64) -> Option<usize> {
        let b = self.starts_m.partition_point(|&x| x <= s);
        b.checked_sub(1)
    }

    /// The value and its rate d/ds at s in piece `b` (zero before the first piece).
    #[inline]
    pub fn value_rate(&self, b: Option<usize>, s: f64) -> (f64, f64) {
        let Some(b) = b else {
            return (0.0, 0.0);
        };
        let c = &self.cubics[b];
        let x = s - self.starts_m[b];
        (
            c[0] + x * (c[1] + x * (c[2] + x * c[3])),
            c[1] + x * (2.0 * c[2] + 3.0 * x * c[3]),
        )
    }

    /// The second derivative d²/ds² at s in piece `b`.
    pub fn curvature(&self, b: Option<usize>, s: f64) -> f64 {
        b.map_or(0.0, |b| {
            let c = &self.cubics[b];
            2.0 * c[2] + 6.0 * c[3] * (s - self.starts_m[b])
        })
    }

    /// The value at s in piece `b`.
    #[inline]
    pub fn value(&self, b: Option<usize>, s: f64) -> f64 {
        b.map_or(0.0, |b| {
            let c = &self.cubics[b];
            let x = s - self.starts_m[b];
            c[0] + x * (c[1] + x * (c[2] + x * c[3]))
        })
    }

    /// The largest value over all positions and the front axle's position there \[m\]:
    /// exact (each piece's ends and the roots of its derivative in it).
    pub fn max(&self) -> (f64, f64) {
        let mut best = (0.0, self.starts_m.first().copied().unwrap_or(0.0));
        for (b, w) in self.starts_m.windows(2).enumerate() {
            let (c, width) = (&self.cubics[b], w[1] - w[0]);
            let mut try_at = |x: f64| {
                if (0.0..=width).contains(&x) {
                    let v = c[0] + x * (c[1] + x * (c[2] + x * c[3]));
                    if v > best.0 {
                        best = (v, w[0] + x);
                    }
                }
            };
            try_at(0.0);
            try_at(width);
            // c₁ + 2c₂x + 3c₃x² = 0
            let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
            if qa.abs() > 1e-300 {
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 {
                    let r = disc.sqrt();
                    // the root without cancellation, and its partner from the product
                    let q = -0.5 * (qb + qb.signum() * r);
                    if q != 0.0 {
                        try_at(q / qa);
                        try_at(qc / q);
                    } else {
                        try_at(0.0);
                    }
                }
            } else if qb.abs() > 1e-300 {
                try_at(-qc / qb);
            }
        }
        best
    }
}

/// The bending moment (sagging positive, M = −EI w″ with w downward) at the left end of a
/// Hermite element of length `h`, as a form on its end displacements (w₁, θ₁, w₂, θ₂).
fn end_moment_left(h: f64, ei: f64) -> [f64; 4] {
    let c = -2.0 * ei / (h * h);
    [-3.0 * c, -2.0 * h * c, 3.0 * c, -h * c]
}

/// `sign` × the shear V = −EI w‴ (constant along an unloaded element) as a form on its end
/// displacements.
fn end_shear(h: f64, ei: f64, sign: f64) -> [f64; 4] {
    let c = -6.0 * ei / (h * h * h) * sign;
    [2.0 * c, h * c, -2.0 * c, h * c]
}

/// What a unit load at ξ inside an element adds to an end force of that element beyond the
/// form on its end displacements: the end forces of the element clamped at both ends (a load
/// at a, b = h − a): moments −ab²/h² (left) and shear b²(h + 2a)/h³ just right of the left
/// end, −a²(h + 2b)/h³ just left of the right end. Each a cubic in ξ = a.
#[derive(Debug, Clone, Copy)]
enum Local {
    MomentLeft,
    ShearLeft,
    ShearRight,
    NegShearRight,
}

impl Local {
    /// The coefficients of the cubic in ξ (c₀ + c₁ξ + c₂ξ² + c₃ξ³).
    fn cubic(self, h: f64) -> [f64; 4] {
        let (h2, h3) = (h * h, h * h * h);
        match self {
            // −a(h − a)²/h² = −(h²a − 2ha² + a³)/h²
            Local::MomentLeft => [0.0, -1.0, 2.0 / h, -1.0 / h2],
            // (h − a)²(h + 2a)/h³ = (h³ − 3ha² + 2a³)/h³
            Local::ShearLeft => [1.0, 0.0, -3.0 / h2, 2.0 / h3],
            // −a²(h + 2(h − a))/h³ = −(3ha² − 2a³)/h³
            Local::ShearRight => [0.0, 0.0, -3.0 / h2, 2.0 / h3],
            Local::NegShearRight => [0.0, 0.0, 3.0 / h2, -2.0 / h3],
        }
    }
}

/// The largest exact static mid-span deflection of each span under the train's axle loads
/// over all train positions (the DAF reference of the statically corrected exact modal
/// solver) \[m\].
pub fn exact_static_max_midspans(model: &Model) -> Vec<f64> {
    let spans = model.bridge.spans.len();
    let outputs: Vec<StaticOutput> = (0..spans)
        .map(|span| StaticOutput::Deflection { span })
        .collect();
    let lines = InfluenceLines::new(&model.bridge, &outputs);
    let axles = model.train.axle_loads();
    (0..spans)
        .map(|s| StaticTrace::new(&lines, s, &axles).max().0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::case::Case;

    fn bridge(json: &str) -> Bridge {
        let case: Case = serde_json::from_str(json).unwrap();
        Bridge::new(&case.resolve().unwrap().bridge)
    }

    #[test]
    fn a_static_trace_is_the_sum_over_the_axles_and_its_maximum_is_exact() {
        // three outputs of a two-span continuous deck (mid-span deflection, end rotation,
        // support moment) under five unequal axles: the trace's cubics against the direct sum
        // Σ P η(s − d) at 2 000 positions, its rate against a central difference, and its
        // maximum against the largest of a 0.1 mm scan (which can only be lower)
        let br = bridge(r#"{"bridge": {"spans_m": [15.0, 20.0], "continuity": "continuous"}}"#);
        let outputs = [
            StaticOutput::Deflection { span: 1 },
            StaticOutput::LeftRotation { span: 0 },
            StaticOutput::Deflection { span: 0 },
        ];
        let lines = InfluenceLines::new(&br, &outputs);
        let axles = [
            (0.0, 1.0e5),
            (2.5, 1.2e5),
            (9.0, 0.8e5),
            (11.5, 1.7e5),
            (30.0, 0.5e5),
        ];
        let total = lines.length_m() + 30.0;
        for i in 0..outputs.len() {
            let tr = StaticTrace::new(&lines, i, &axles);
            let direct =
                |s: f64| -> f64 { axles.iter().map(|&(d, p)| p * lines.at(i, s - d)).sum() };
            let scale = (0..=2000)
                .map(|k| direct(total * k as f64 / 2000.0).abs())
                .fold(0.0, f64::max);
            let (mut worst, mut worst_rate) = (0.0f64, 0.0f64);
            for k in 0..=2000 {
                let s = -1.0 + (total + 2.0) * k as f64 / 2000.0;
                let (v, r) = tr.value_rate(tr.piece(s), s);
                worst = worst.max((v - direct(s)).abs() / scale);
                let h = 1e-5;
                let fd = (direct(s + h) - direct(s - h)) / (2.0 * h);
                // away from the kinks (an axle on a support or node): the rate is one-sided there
                if tr.piece(s - h) == tr.piece(s + h) {
                    worst_rate = worst_rate.max((r - fd).abs() / scale);
                }
            }
            // measured: values ≤ 4.0e-16 of the largest, rates ≤ 4.2e-11 per m (the central
            // difference's own error)
            assert!(worst < 4e-15, "output {i}: {worst}");
            assert!(worst_rate < 4e-10, "output {i}: {worst_rate}");
            let scan = (0..=((total / 1e-4) as usize))
                .map(|k| direct(k as f64 * 1e-4))
                .fold(f64::NEG_INFINITY, f64::max);
            let (max, at) = tr.max();
            assert!(max >= scan - 1e-14 * scale, "output {i}: {max} < {scan}");
            // the 0.1 mm scan falls short of the true maximum by its curvature times (0.05 mm)²/2
            // at most (measured ≤ 5.9e-11 of the largest value)
            assert!(max - scan < 1e-9 * scale, "output {i}: {max} vs {scan}");
            assert!((direct(at) - max).abs() < 1e-14 * scale);
            println!(
                "output {i}: trace {worst:.1e}, rate {worst_rate:.1e}, max − scan {:.1e}",
                (max - scan) / scale
            );
        }
    }

    #[test]
    fn influence_lines_of_a_simply_supported_span_are_the_textbook_ones() {
        // the closed forms written here: a unit load at x on a span L (b = L − x),
        // w(L/2) = x(3L² − 4x²)/(48 EI) for x ≤ L/2, θ(0) = b(L² − b²)/(6 EI L),
        // θ(L) = −x(L² − x²)/(6 EI L)
        let br = bridge(r#"{"bridge": {"span_m": 24.0}}"#);
        let (l, ei) = (br.spans[0].length_m, br.spans[0].ei_n_m2);
        let outputs = [
            StaticOutput::Deflection { span: 0 },
            StaticOutput::LeftRotation { span: 0 },
            StaticOutput::RightRotation { span: 0 },
        ];
        let lines = InfluenceLines::new(&br, &outputs);
        let mut worst = 0.0f64;
        for i in 0..=48 {
            let x = l * i as f64 / 48.0;
            let xm = x.min(l - x);
            let b = l - x;
            let refs = [
                xm * (3.0 * l * l - 4.0 * xm * xm) / (48.0 * ei),
                b * (l * l - b * b) / (6.0 * ei * l),
                -x * (l * l - x * x) / (6.0 * ei * l),
            ];
            let scale = [
                l.powi(3) / (48.0 * ei),
                l * l / (16.0 * ei),
                l * l / (16.0 * ei),
            ];
            for (k, r) in refs.iter().enumerate() {
                worst = worst.max((lines.at(k, x) - r).abs() / scale[k]);
            }
        }
        // measured 4e-16 of the largest ordinate: round-off (cubic Hermite elements are exact)
        assert!(worst < 1e-13, "{worst:e}");
        assert_eq!(lines.at(0, -0.1), 0.0);
        assert_eq!(lines.at(0, l + 0.1), 0.0);
    }

    #[test]
    fn a_continuous_two_span_beam_has_the_textbook_mid_span_deflection() {
        // two equal continuous spans, a unit load at the middle of the first:
        // w = 23 L³/(1536 EI) there (three-moment equation)
        let br = bridge(r#"{"bridge": {"spans_m": [20.0, 20.0], "continuity": "continuous"}}"#);
        let (l, ei) = (20.0, br.spans[0].ei_n_m2);
        let lines = InfluenceLines::new(&br, &[StaticOutput::Deflection { span: 0 }]);
        let w = lines.at(0, 0.5 * l);
        let r = 23.0 * l.powi(3) / (1536.0 * ei);
        // measured 1e-15 relative
        assert!((w - r).abs() / r < 1e-12, "{w} vs {r}");
    }

    #[test]
    fn force_lines_of_a_simply_supported_span_are_the_textbook_ones() {
        // a unit load at x on a span L: M(L/2) = x/2 (x ≤ L/2), V(0⁺) = R_A = (L − x)/L,
        // V(L⁻) = −x/L, R_B = x/L, no moment over the end supports
        let br = bridge(r#"{"bridge": {"span_m": 17.5}}"#);
        let l = br.spans[0].length_m;
        let outputs = [
            StaticOutput::MidspanMoment { span: 0 },
            StaticOutput::LeftShear { span: 0 },
            StaticOutput::RightShear { span: 0 },
            StaticOutput::Reaction { support: 0 },
            StaticOutput::Reaction { support: 1 },
            StaticOutput::SupportMoment { support: 0 },
        ];
        let lines = InfluenceLines::new(&br, &outputs);
        let mut worst = 0.0f64;
        for i in 1..96 {
            let x = l * i as f64 / 96.0;
            let refs = [
                0.5 * x.min(l - x),
                (l - x) / l,
                -x / l,
                (l - x) / l,
                x / l,
                0.0,
            ];
            let scale = [0.25 * l, 1.0, 1.0, 1.0, 1.0, 0.25 * l];
            for (k, r) in refs.iter().enumerate() {
                worst = worst.max((lines.at(k, x) - r).abs() / scale[k]);
            }
        }
        // measured 4.4e-16: the clamped-element end forces and the dual forms are exact
        assert!(worst < 1e-14, "{worst:e}");
    }

    #[test]
    fn force_lines_of_an_unequal_continuous_two_span_beam_follow_the_three_moment_equation() {
        // spans L₁ = 24 m, L₂ = 16 m, one EI; a unit load at a in span 1 (b = L₁ − a):
        // M_B = −a(L₁² − a²)/(2 L₁ (L₁ + L₂)); R_A = b/L₁ + M_B/L₁, R_C = M_B/L₂,
        // R_B = 1 − R_A − R_C; in span 2 at c from C the mirror image
        let br = bridge(r#"{"bridge": {"spans_m": [24.0, 16.0], "continuity": "continuous"}}"#);
        let (l1, l2) = (24.0, 16.0);
        let outputs = [
            StaticOutput::SupportMoment { support: 1 },
            StaticOutput::Reaction { support: 0 },
            StaticOutput::Reaction { support: 1 },
            StaticOutput::Reaction { support: 2 },
            StaticOutput::MidspanMoment { span: 0 },
            StaticOutput::RightShear { span: 0 },
            StaticOutput::LeftShear { span: 1 },
        ];
        let lines = InfluenceLines::new(&br, &outputs);
        let mut worst = 0.0f64;
        for i in 1..160 {
            let x = (l1 + l2) * i as f64 / 160.0;
            if (x - l1).abs() < 1e-9 {
                continue;
            }
            let (mb, ra, rc) = if x < l1 {
                let (a, b) = (x, l1 - x);
                let mb = -a * (l1 * l1 - a * a) / (2.0 * l1 * (l1 + l2));
                (mb, b / l1 + mb / l1, mb / l2)
            } else {
                let c = l1 + l2 - x;
                let mb = -c * (l2 * l2 - c * c) / (2.0 * l2 * (l1 + l2));
                (mb, mb / l1, (l2 - c) / l2 + mb / l2)
            };
            let rb = 1.0 - ra - rc;
            let m_mid = ra * 0.5 * l1 - (0.5 * l1 - x).max(0.0);
            let v_left_of_b = ra - if x < l1 { 1.0 } else { 0.0 };
            let refs = [mb, ra, rb, rc, m_mid, v_left_of_b, v_left_of_b + rb];
            let scale = [l1 / 4.0, 1.0, 1.0, 1.0, l1 / 4.0, 1.0, 1.0];
            for (k, r) in refs.iter().enumerate() {
                worst = worst.max((lines.at(k, x) - r).abs() / scale[k]);
            }
        }
        // measured 1.1e-15
        assert!(worst < 1e-14, "{worst:e}");
    }

    #[test]
    fn a_pier_between_two_simply_supported_spans_carries_both_bearings() {
        let br = bridge(r#"{"bridge": {"spans_m": [20.0, 30.0]}}"#);
        let outputs = [
            StaticOutput::Reaction { support: 1 },
            StaticOutput::SupportMoment { support: 1 },
        ];
        let lines = InfluenceLines::new(&br, &outputs);
        for x in [3.0, 10.0, 19.0, 21.0, 35.0, 49.0] {
            let r = if x < 20.0 {
                x / 20.0
            } else {
                (50.0 - x) / 30.0
            };
            assert!((lines.at(0, x) - r).abs() < 1e-12, "{x}");
            assert_eq!(lines.at(1, x), 0.0);
        }
    }
}
