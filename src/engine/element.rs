//! The exact bar element: dynamic stiffness and shape functions of a uniform, uniformly
//! damped bar segment, `EA U'' + (m ω² − i ω c) U = 0`, solved in closed form.
//!
//! With `κ² = (mω² − iωc)/EA` and `z = κh`, the element's end forces are
//! `EAκ [[cot z, −csc z], [−csc z, cot z]] [U_a, U_b]` (exact for any h). In a heavily
//! damped string `Im z` is large and `sin z` overflows; every ratio here is written with
//! `e^{2iz}`, `|e^{2iz}| ≤ 1`, so it stays finite (see `stable` below).

use num_complex::Complex64 as C;

/// Above this `|Im z|`, the exponential forms are used (direct sin/cos would lose digits
/// to cancellation at e^{2|Im z|} ≳ 2e4 and overflow past ~700).
const DIRECT_LIMIT: f64 = 5.0;

/// Dynamic stiffness of one exact element.
#[derive(Debug, Clone, Copy)]
pub struct BarElement {
    /// Axial rigidity EA, N.
    pub ea: f64,
    /// Length, m.
    pub h: f64,
    /// Diagonal entry `EAκ cot κh`, N/m.
    pub k11: C,
    /// Off-diagonal entry `−EAκ csc κh`, N/m.
    pub k12: C,
    /// Correction for damping that varies linearly along the element (0 for uniform
    /// damping, see [`Self::with_gradient`]), N/m: the diagonal is `k11 − g` at end a and
    /// `k11 + g` at end b, and the axial force anywhere inside gains `g U`.
    pub g: C,
    /// `(κh)²`.
    w: C,
}

/// `|w|` up to which the entries come from the power series in `w = (κh)²`: the series
/// of `z cot z` and `z csc z` converge for `|w| < π²` with term ratio → `|w|/π²`, so at
/// `|w| ≤ 1` the 18 terms below leave a tail under 3e-18. The 6 m elements of the
/// default mesh have `|w|` ≈ 2e-2 at 19 Hz; past |w| = 1, where the vibration dies in
/// a heavily damped string, the entries take the trigonometric form.
const SERIES_LIMIT: f64 = 1.0;

/// Taylor coefficients of `z cot z` in `w = z²`: `(−4)ⁿ B₂ₙ / (2n)!`.
const ZCOT: [f64; 18] = [
    1.0,
    -0.3333333333333333,
    -0.022222222222222223,
    -0.0021164021164021165,
    -0.00021164021164021165,
    -2.1377799155576935e-05,
    -2.1644042808063972e-06,
    -2.1925947851873778e-07,
    -2.2214608789979678e-08,
    -2.2507846516808994e-09,
    -2.2805151204592183e-10,
    -2.3106432599002624e-11,
    -2.3411706819824882e-12,
    -2.3721017400233653e-13,
    -2.4034415333307705e-14,
    -2.4351954029183367e-15,
    -2.4673688045172075e-16,
    -2.499967277122081e-17,
];

/// Taylor coefficients of `z csc z` in `w = z²`: `(−1)ⁿ⁺¹ 2 (2²ⁿ⁻¹ − 1) B₂ₙ / (2n)!`.
const ZCSC: [f64; 18] = [
    1.0,
    0.16666666666666666,
    0.019444444444444445,
    0.00205026455026455,
    0.0002099867724867725,
    2.1336045641601196e-05,
    2.1633474427786596e-06,
    2.192327134456764e-07,
    2.2213930853920414e-08,
    2.2507674795567867e-09,
    2.280510770721821e-10,
    2.3106421580996967e-11,
    2.3411704028931947e-12,
    2.3721016693292245e-13,
    2.4034415154237358e-14,
    2.435195398382432e-15,
    2.4673688033682493e-16,
    2.4999672768310465e-17,
];

/// `d/dw` of the two series, `(n + 1) c₍ₙ₊₁₎`, for the Jacobian (see [`JACOBIAN_TERMS`]).
const ZCOT_D: [f64; 17] = derivative(&ZCOT);
/// `d/dw` of the `z csc z` series.
const ZCSC_D: [f64; 17] = derivative(&ZCSC);

const fn derivative(c: &[f64; 18]) -> [f64; 17] {
    let mut d = [0.0; 17];
    let mut n = 0;
    while n < 17 {
        d[n] = (n + 1) as f64 * c[n + 1];
        n += 1;
    }
    d
}

/// Taylor coefficients of `sin x / x` in `x²`: `(−1)ᵏ / (2k + 1)!`.
const SINC: [f64; 12] = [
    1.0,
    -0.16666666666666666,
    0.008333333333333333,
    -0.0001984126984126984,
    2.7557319223985893e-06,
    -2.505210838544172e-08,
    1.6059043836821613e-10,
    -7.647163731819816e-13,
    2.8114572543455206e-15,
    -8.22063524662433e-18,
    1.9572941063391263e-20,
    -3.868170170630684e-23,
];

/// Taylor coefficients of `cos x` in `x²`: `(−1)ᵏ / (2k)!`.
const COS: [f64; 12] = [
    1.0,
    -0.5,
    0.041666666666666664,
    -0.001388888888888889,
    2.48015873015873e-05,
    -2.755731922398589e-07,
    2.08767569878681e-09,
    -1.1470745597729725e-11,
    4.779477332387385e-14,
    -1.5619206968586225e-16,
    4.110317623312165e-19,
    -8.896791392450574e-22,
];

/// Upper bounds on `|w|²` of the ranges the term counts below are given for.
const TERM_BUCKETS: [f64; 5] = [1e-6, 1e-4, 2.5e-3, 0.0625, 0.25];

/// Terms of [`ZCOT`] and [`ZCSC`] per range of [`TERM_BUCKETS`] (then past the last):
/// the first omitted term `|c_N| |w|^N` stays below 1e-17 (the coefficients fall like
/// `π⁻²ⁿ`).
const SERIES_TERMS: [usize; 6] = [6, 7, 9, 12, 18, 18];

/// Terms of the derivative series [`ZCOT_D`], [`ZCSC_D`] for Newton's Jacobian: the
/// first omitted term stays below 1e-13 of the leading one. The Jacobian only steers
/// the iteration (the residual is always that of the exact entries), so its last digits
/// buy nothing.
const JACOBIAN_TERMS: [usize; 6] = [4, 5, 6, 9, 11, 17];

/// Terms of [`SINC`] and [`COS`] at any `v` with `|v| ≤ |w|`: the first omitted term
/// `|v|ⁿ / (2n)!` stays below 1e-17.
const FACTORIAL_TERMS: [usize; 6] = [5, 6, 7, 8, 10, 10];

/// The count of `counts` for the range of [`TERM_BUCKETS`] that `w` falls in.
#[inline(always)]
fn terms(w: C, counts: &[usize; 6]) -> usize {
    let a = w.norm_sqr();
    counts[TERM_BUCKETS
        .iter()
        .position(|&b| a <= b)
        .unwrap_or(TERM_BUCKETS.len())]
}

/// `(Σ aₙ wⁿ, Σ bₙ wⁿ)` over the first `n` coefficients, dispatched to a fixed length
/// for each term count the callers use, so that the evaluation unrolls (the element
/// build is the wave solver's innermost work).
#[inline(always)]
fn series2(a: &[f64], b: &[f64], n: usize, w: C) -> (C, C) {
    match n {
        4 => series2_fixed::<4>(a, b, w),
        5 => series2_fixed::<5>(a, b, w),
        6 => series2_fixed::<6>(a, b, w),
        7 => series2_fixed::<7>(a, b, w),
        8 => series2_fixed::<8>(a, b, w),
        9 => series2_fixed::<9>(a, b, w),
        10 => series2_fixed::<10>(a, b, w),
        11 => series2_fixed::<11>(a, b, w),
        12 => series2_fixed::<12>(a, b, w),
        17 => series2_fixed::<17>(a, b, w),
        18 => series2_fixed::<18>(a, b, w),
        _ => (horner(&a[..n], w), horner(&b[..n], w)),
    }
}

#[inline(always)]
fn series2_fixed<const N: usize>(a: &[f64], b: &[f64], w: C) -> (C, C) {
    let (a, b): (&[f64; N], &[f64; N]) = (
        a[..N].try_into().expect("N coefficients"),
        b[..N].try_into().expect("N coefficients"),
    );
    (estrin(a, w), estrin(b, w))
}

/// `Σ aₖ wᵏ` by Estrin's scheme: `a₀ + a₁w`, `a₂ + a₃w`, … then pairs of those with
/// w², then with w⁴, and so on. Horner's rule is one chain of N − 1 dependent complex
/// multiply-adds, and the element builds wait on it: the tree is ⌈log₂ N⌉ deep, and a
/// baseline request took 4 % less time with it (alternating runs of the same loop).
#[inline(always)]
fn estrin<const N: usize>(a: &[f64; N], w: C) -> C {
    let mut t = [C::new(0.0, 0.0); N];
    let mut len = N.div_ceil(2);
    // The first level's coefficients are real: two products, not four.
    for (j, tj) in t.iter_mut().enumerate().take(len) {
        *tj = match a.get(2 * j + 1) {
            Some(&c) => C::new(a[2 * j] + c * w.re, c * w.im),
            None => C::new(a[2 * j], 0.0),
        };
    }
    let mut p = w * w;
    while len > 1 {
        let half = len.div_ceil(2);
        for j in 0..half {
            t[j] = if 2 * j + 1 < len {
                t[2 * j] + t[2 * j + 1] * p
            } else {
                t[2 * j]
            };
        }
        len = half;
        if len > 1 {
            p = p * p;
        }
    }
    t[0]
}

/// `Σ aₖ wᵏ` by Horner's rule (any length; the reference [`estrin`] is tested against).
fn horner(a: &[f64], w: C) -> C {
    a.iter().rev().fold(C::new(0.0, 0.0), |p, &x| p * w + x)
}

/// The square root of `v` with `Im ≥ 0`, algebraically (num-complex goes through polar
/// form: a hypot, an atan2 and a sin_cos).
#[inline(always)]
fn sqrt_upper(v: C) -> C {
    let r = (v.re * v.re + v.im * v.im).sqrt();
    if r == 0.0 || !r.is_finite() {
        let root = v.sqrt();
        return if root.im < 0.0 { -root } else { root };
    }
    let t = (0.5 * (r + v.re.abs())).sqrt();
    let root = if v.re >= 0.0 {
        C::new(t, 0.5 * v.im / t)
    } else {
        C::new(0.5 * v.im.abs() / t, t.copysign(v.im))
    };
    if root.im < 0.0 { -root } else { root }
}

/// What the elements of one bar section need at one ω, whatever their damping: the
/// quotients [`BarElement::new`] would take for each, taken once. The wave solver builds
/// every element of a link several times per solve, and the divisions were most of a
/// build's time; the same quotients give the same element, bit for bit.
#[derive(Debug, Clone, Copy)]
pub struct Section {
    ea: f64,
    h: f64,
    omega: f64,
    /// `m ω² / EA`, 1/m².
    mass_term: f64,
    /// `EA / h`, N/m.
    stiff: f64,
}

impl Section {
    /// The section of rigidity `ea`, linear mass `m` and length `h` at ω.
    pub fn new(ea: f64, m: f64, omega: f64, h: f64) -> Self {
        Section {
            ea,
            h,
            omega,
            mass_term: m * omega * omega / ea,
            stiff: ea / h,
        }
    }

    /// Its element with damping per length `c`.
    ///
    /// Forced inline, with the helpers it calls (`terms`, `series2`, `cot_csc`,
    /// `sqrt_upper`): a build is a few dozen flops, called for every element several
    /// times a solve, and LLVM kept each a call. Inlined (with the block solve's
    /// `pivot_row`) they cut a baseline wave solve's instructions by 7 % (callgrind): the
    /// inlining the PGO build found for itself.
    #[inline(always)]
    pub fn element(&self, c: f64) -> BarElement {
        let (ea, h) = (self.ea, self.h);
        let k2 = C::new(self.mass_term, -self.omega * c / ea);
        let w = k2 * (h * h);
        let (k11, k12) = if w.norm_sqr() <= SERIES_LIMIT * SERIES_LIMIT {
            // z cot z and z csc z are entire in w = z² inside |w| < π²: no trigonometry.
            let n = terms(w, &SERIES_TERMS);
            let (g, s) = series2(&ZCOT, &ZCSC, n, w);
            (g * self.stiff, -s * self.stiff)
        } else {
            let kappa = sqrt_upper(k2);
            let (cot, csc) = cot_csc(kappa * h);
            let s = kappa * ea;
            (s * cot, -s * csc)
        };
        BarElement {
            ea,
            h,
            k11,
            k12,
            g: C::new(0.0, 0.0),
            w,
        }
    }
}

impl BarElement {
    /// Build from rigidity `ea`, linear mass `m`, damping per length `c`, ω and length h.
    pub fn new(ea: f64, m: f64, c: f64, omega: f64, h: f64) -> Self {
        Section::new(ea, m, omega, h).element(c)
    }

    /// The element whose damping is this one's `c̄` on average but varies along it, with
    /// `g = (√3/12) iωh (c₂ − c₁)` from its values `c₁`, `c₂` at the two Gauss points
    /// (`t = h/2 ∓ h/(2√3)`): the fourth-order Magnus step of the bar's equations, whose
    /// commutator term `(√3/12) h² [A₂, A₁]` is diagonal, split symmetrically around
    /// the exact element at `c̄`. To first order in it the diagonal entries become
    /// `k11 ∓ g` (the consistent damping matrix's `∫ iωc φ²` gives the same `∓g` for a
    /// linear c) and the end forces gain `g U`.
    pub fn with_gradient(mut self, g: C) -> Self {
        self.g = g;
        self
    }

    /// Diagonal entries at end a and end b, N/m.
    #[inline]
    pub fn diagonal(&self) -> (C, C) {
        (self.k11 - self.g, self.k11 + self.g)
    }

    /// Wavenumber κ with Im κ ≥ 0, 1/m (from w = (κh)²; not stored: the assembly needs
    /// only the entries).
    pub fn kappa(&self) -> C {
        sqrt_upper(self.w) / self.h
    }

    /// Derivatives `(∂k11/∂c, ∂k12/∂c)` of the entries with respect to the damping per
    /// length c at fixed ω (for Newton's method on self-consistent damping). With
    /// `w = κ²h²`, `∂w/∂c = −iωh²/EA`, `k11 = (EA/h) z cot z`, `k12 = −(EA/h) z csc z`:
    /// in the series range `(−iωh g'(w), iωh s'(w))`; beyond it, through κ:
    /// `∂κ/∂c = −iω/(2κ EA)`, `∂(κ cot κh)/∂κ = cot z − z csc² z`,
    /// `∂(−κ csc κh)/∂κ = csc z (z cot z − 1)`.
    pub fn d_dc(&self, omega: f64) -> (C, C) {
        if self.w.norm_sqr() <= SERIES_LIMIT * SERIES_LIMIT {
            let f = C::new(0.0, omega * self.h);
            let n = terms(self.w, &JACOBIAN_TERMS);
            let (g, s) = series2(&ZCOT_D, &ZCSC_D, n, self.w);
            return (-f * g, f * s);
        }
        self.d_dc_trig(omega)
    }

    /// [`Self::d_dc`] through κ and trigonometry (any `w`).
    fn d_dc_trig(&self, omega: f64) -> (C, C) {
        let kappa = self.kappa();
        let z = kappa * self.h;
        let (cot, csc) = cot_csc(z);
        let f = C::new(0.0, -omega) / (2.0 * kappa);
        let d11 = cot - z * csc * csc;
        let d12 = csc * (z * cot - 1.0);
        (f * d11, f * d12)
    }

    /// Displacement and axial force (tension positive) at `t` from end a, given the end
    /// displacements `ua`, `ub`.
    pub fn interpolate(&self, ua: C, ub: C, t: f64) -> (C, C) {
        let t = t.clamp(0.0, self.h);
        if self.w.norm_sqr() <= SERIES_LIMIT * SERIES_LIMIT {
            // With τ = t/h: sin κt / sin κh = τ sinc(κt) · z csc z and
            // κ EA cos κt / sin κh = (EA/h) cos κt · z csc z, where z csc z = −k12 h/EA
            // and sinc, cos are entire in w τ²: no trigonometry.
            let (tau, rest) = (t / self.h, (self.h - t) / self.h);
            let zcsc = -self.k12 * (self.h / self.ea);
            let n = terms(self.w, &FACTORIAL_TERMS);
            let (sinc_t, cos_t) = series2(&SINC, &COS, n, self.w * (tau * tau));
            let (sinc_r, cos_r) = series2(&SINC, &COS, n, self.w * (rest * rest));
            let u = (ua * (sinc_r * rest) + ub * (sinc_t * tau)) * zcsc;
            let n = (ub * cos_t - ua * cos_r) * zcsc * (self.ea / self.h) + self.g * u;
            return (u, n);
        }
        self.interpolate_trig(ua, ub, t)
    }

    /// [`Self::interpolate`] through κ and trigonometry (any `w`).
    fn interpolate_trig(&self, ua: C, ub: C, t: f64) -> (C, C) {
        let kappa = self.kappa();
        let [(s_rest, c_rest), (s_t, c_t)] = ratios(kappa, [self.h - t, t], self.h);
        let u = ua * s_rest + ub * s_t;
        let n = kappa * self.ea * (-ua * c_rest + ub * c_t) + self.g * u;
        (u, n)
    }

    /// End forces (tension at a, tension at b) for end displacements `ua`, `ub`.
    pub fn end_forces(&self, ua: C, ub: C) -> (C, C) {
        let (ka, kb) = self.diagonal();
        (-(ka * ua + self.k12 * ub), self.k12 * ua + kb * ub)
    }
}

/// `(cot z, csc z)` for `Im z ≥ 0`, finite for any `Im z`.
#[inline(always)]
fn cot_csc(z: C) -> (C, C) {
    if z.im < DIRECT_LIMIT {
        let (s, c) = sin_cos(z);
        let inv = s.inv();
        (c * inv, inv)
    } else {
        // q = e^{2iz}, |q| = e^{-2 Im z} ≪ 1.
        let q = exp_i(z * 2.0);
        let e = exp_i(z);
        let den = q - 1.0;
        (C::i() * (q + 1.0) / den, C::i() * 2.0 * e / den)
    }
}

/// `e^{iz} = e^{−Im z} (cos Re z + i sin Re z)` from one [`libm`] sincos (see
/// [`sin_cos`]) and one `exp`: num-complex's `exp` calls glibc's sin and cos apart.
#[inline]
fn exp_i(z: C) -> C {
    let (s, c) = libm::sincos(z.re);
    let m = (-z.im).exp();
    C::new(m * c, m * s)
}

/// `(sin z, cos z)` from one `sincos` and one `exp_m1` (num-complex calls four
/// transcendental functions for each); accurate for small `Im z` too. The sincos is
/// [`libm`]'s (musl's, in Rust): glibc's saves and restores the rounding mode on every
/// call, 17 ns against 9.5 here, and libm gives the same bits whatever the host's C library.
fn sin_cos(z: C) -> (C, C) {
    let (sx, cx) = libm::sincos(z.re);
    let em1 = z.im.exp_m1();
    let e = 1.0 + em1;
    let sh = 0.5 * em1 * (1.0 + 1.0 / e);
    let ch = 1.0 + 0.5 * em1 * em1 / e;
    (C::new(sx * ch, cx * sh), C::new(cx * ch, -sx * sh))
}

/// `(sin κt / sin κh, cos κt / sin κh)` at each `t` of `ts` (`0 ≤ t ≤ h`, `Im κ ≥ 0`),
/// finite for any damping. The denominator, a function of κh alone, is taken once for
/// both points of an interpolation.
fn ratios(kappa: C, ts: [f64; 2], h: f64) -> [(C, C); 2] {
    let zh = kappa * h;
    if zh.im < DIRECT_LIMIT {
        let inv = sin_cos(zh).0.inv();
        ts.map(|t| {
            let (st, ct) = sin_cos(kappa * t);
            (st * inv, ct * inv)
        })
    } else {
        let den = exp_i(zh * 2.0) - 1.0;
        ts.map(|t| {
            let decay = exp_i(kappa * (h - t)); // |·| = e^{-Im κ (h−t)} ≤ 1
            let q_t = exp_i(kappa * (2.0 * t));
            (
                decay * (q_t - 1.0) / den,
                C::i() * decay * (q_t + 1.0) / den,
            )
        })
    }
}

/// Undamped element entries `(k11, k12)` at ω for the natural-frequency count, and the
/// number of its own clamped–clamped modes strictly below ω (Wittrick–Williams J₀).
pub fn undamped_entries(ea: f64, m: f64, omega: f64, h: f64) -> (f64, f64, usize) {
    let (k11, k12, j0, _) = undamped_entries_at(ea / h, omega * (m / ea).sqrt() * h);
    (k11, k12, j0)
}

/// [`undamped_entries`] from the element's static stiffness `EA/h` and `z = kh`
/// (callers that sweep ω keep `h √(m/EA)` and multiply), and `sin kh`, whose zeros are
/// the element's poles.
pub fn undamped_entries_at(stiff: f64, z: f64) -> (f64, f64, usize, f64) {
    if z < 1e-8 {
        // Static limit, with the consistent-mass correction (m ω² h = (EA/h) z²).
        let k11 = stiff * (1.0 - z * z / 3.0);
        let k12 = -stiff * (1.0 + z * z / 6.0);
        return (k11, k12, 0, z);
    }
    // libm's sincos, as `sin_cos` above explains.
    let (s, c) = libm::sincos(z);
    // J₀ from the same rounding as the entries: sin z > 0 on (2kπ, (2k+1)π). Near a
    // pole, floor(z/π) and the sign of sin z can disagree by one ulp; trusting the sign
    // keeps J(ω) = J₀ + s{K} monotone there.
    let turns = z * std::f64::consts::FRAC_1_PI;
    // z > 0: truncation is the floor (and no libm call).
    let mut j0 = turns as usize;
    let expect_positive = j0.is_multiple_of(2);
    if (s > 0.0) != expect_positive {
        let frac = turns - j0 as f64;
        if frac < 0.5 {
            j0 = j0.saturating_sub(1);
        } else {
            j0 += 1;
        }
    }
    let zs = stiff * z / s;
    (zs * c, -zs, j0, s)
}

/// Slopes of [`undamped_entries_at`] in z, `(dk11/dz, dk12/dz, cot z)`, from its
/// entries `k11 = s z cot z`, `k12 = −s z csc z` (`s = EA/h`) and the reciprocals
/// `1/s`, `1/z` (the natural-frequency search evaluates this for every element at every
/// step: no divisions). For Newton steps, so a few digits would do, but these are good
/// to ~1e-11.
pub fn undamped_slopes(
    (stiff, inv_stiff): (f64, f64),
    (z, inv_z): (f64, f64),
    k11: f64,
    k12: f64,
) -> (f64, f64, f64) {
    let cot = k11 * inv_stiff * inv_z;
    if z < 0.01 {
        // The closed forms cancel like 1/z²: the series of z cot z and z csc z.
        let z2 = z * z;
        let d11 = -stiff * z * (2.0 / 3.0 + z2 * (4.0 / 45.0 + z2 * (4.0 / 315.0)));
        let d12 = -stiff * z * (1.0 / 3.0 + z2 * (7.0 / 90.0 + z2 * (31.0 / 2520.0)));
        return (d11, d12, cot);
    }
    (
        (k11 - k12 * k12 * inv_stiff) * inv_z,
        k12 * inv_z * (1.0 - k11 * inv_stiff),
        cot,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn undamped_slopes_are_the_derivatives_of_the_entries() {
        let stiff = 7e8 / 3.0;
        // d(z cot z)/dz and d(z csc z)/dz: from sin and cos where that is accurate, else
        // from four more terms of the series than the code uses.
        let reference = |z: f64| -> (f64, f64) {
            if z >= 0.05 {
                let (s, c) = z.sin_cos();
                (c / s - z / (s * s), (s - z * c) / (s * s))
            } else {
                let z2 = z * z;
                let cot = [
                    -2.0 / 3.0,
                    -4.0 / 45.0,
                    -4.0 / 315.0,
                    -8.0 / 4725.0,
                    -4.0 / 18711.0,
                ];
                let csc = [
                    1.0 / 3.0,
                    7.0 / 90.0,
                    31.0 / 2520.0,
                    127.0 / 75600.0,
                    73.0 / 342144.0,
                ];
                let series = |a: &[f64]| z * a.iter().rev().fold(0.0, |acc, &c| acc * z2 + c);
                (series(&cot), series(&csc))
            }
        };
        for z in [
            1e-9, 1e-4, 0.0099, 0.01, 0.02, 0.1, 0.3, 0.7, 2.0, 3.0, 4.5, 9.0,
        ] {
            let (k11, k12, _, _) = undamped_entries_at(stiff, z);
            let (d11, d12, cot) = undamped_slopes((stiff, 1.0 / stiff), (z, 1.0 / z), k11, k12);
            let (r11, r12) = reference(z);
            assert_relative_eq!(d11, stiff * r11, max_relative = 1e-9);
            assert_relative_eq!(d12, -stiff * r12, max_relative = 1e-9);
            assert_relative_eq!(cot, 1.0 / z.tan(), max_relative = 1e-9);
            if z > 0.5 {
                // And against central differences of the entries themselves.
                let h = 1e-6 * z;
                let (p, m) = (
                    undamped_entries_at(stiff, z + h),
                    undamped_entries_at(stiff, z - h),
                );
                let scale = stiff * z * (1.0 + cot.abs());
                assert!(
                    (d11 - (p.0 - m.0) / (2.0 * h)).abs() <= 1e-6 * scale,
                    "z {z}"
                );
                assert!(
                    (d12 - (p.1 - m.1) / (2.0 * h)).abs() <= 1e-6 * scale,
                    "z {z}"
                );
            }
        }
    }

    #[test]
    fn static_limit_is_the_bar_stiffness() {
        let e = BarElement::new(7e8, 26.0, 0.0, 1e-6, 3.0);
        assert_relative_eq!(e.k11.re, 7e8 / 3.0, max_relative = 1e-9);
        assert_relative_eq!(e.k12.re, -7e8 / 3.0, max_relative = 1e-9);
    }

    #[test]
    fn direct_and_exponential_forms_agree_where_both_hold() {
        // Im z ≈ 5.3 via heavy damping: compare the exponential form with direct trig.
        let el = BarElement::new(7e8, 26.0, 6e6, 119.0, 10.0);
        let z = el.kappa() * el.h;
        assert!(
            z.im > DIRECT_LIMIT,
            "case must exercise the stable branch: {z}"
        );
        let s = z.sin();
        assert_relative_eq!(
            (el.kappa() * el.ea * z.cos() / s).re,
            el.k11.re,
            max_relative = 1e-10
        );
        assert_relative_eq!(
            (el.kappa() * el.ea * z.cos() / s).im,
            el.k11.im,
            max_relative = 1e-10
        );
        let (u, _) = el.interpolate(C::new(1.0, 0.0), C::new(0.0, 0.0), 3.0);
        let direct = (el.kappa() * 7.0).sin() / s;
        assert_relative_eq!(u.re, direct.re, max_relative = 1e-9);
        assert_relative_eq!(u.im, direct.im, max_relative = 1e-9);
    }

    #[test]
    fn damping_derivative_matches_finite_differences() {
        for (c, h) in [(50.0, 3.0), (5e4, 3.0), (6e6, 10.0), (5.0, 0.5)] {
            let el = BarElement::new(7e8, 26.0, c, 119.0, h);
            let dc = 1e-4 * c.max(100.0);
            let hi = BarElement::new(7e8, 26.0, c + dc, 119.0, h);
            let lo = BarElement::new(7e8, 26.0, c - dc, 119.0, h);
            let (d11, d12) = el.d_dc(119.0);
            let f11 = (hi.k11 - lo.k11) / (2.0 * dc);
            let f12 = (hi.k12 - lo.k12) / (2.0 * dc);
            assert!(
                (d11 - f11).norm() <= 1e-5 * d11.norm(),
                "c={c}: {d11} vs {f11}"
            );
            assert!(
                (d12 - f12).norm() <= 1e-5 * d12.norm().max(1e-3 * d11.norm()),
                "c={c}: {d12} vs {f12}"
            );
        }
    }

    /// Elements across the series range, `|w|` from ~1e-4 to 1: undamped, light and
    /// heavy damping.
    fn series_range() -> Vec<BarElement> {
        [
            (0.0, 0.5),
            (50.0, 0.5),
            (50.0, 3.0),
            (5e3, 3.0),
            (5e4, 3.0),
            (2e5, 3.0),
            (1e3, 9.0),
        ]
        .into_iter()
        .map(|(c, h)| {
            let el = BarElement::new(7e8, 26.0, c, 119.0, h);
            assert!(
                el.w.norm() <= SERIES_LIMIT,
                "{c} {h}: |w| = {}",
                el.w.norm()
            );
            el
        })
        .collect()
    }

    #[test]
    fn series_and_trigonometric_damping_derivatives_agree() {
        for el in series_range() {
            let (w, h) = (el.w, el.h);
            let (s11, s12) = el.d_dc(119.0);
            let (t11, t12) = el.d_dc_trig(119.0);
            assert!(
                (s11 - t11).norm() <= 1e-11 * t11.norm(),
                "{w} {h}: {s11} vs {t11}"
            );
            assert!(
                (s12 - t12).norm() <= 1e-11 * t11.norm(),
                "{w} {h}: {s12} vs {t12}"
            );
        }
    }

    #[test]
    fn series_and_trigonometric_interpolation_agree() {
        let (ua, ub) = (C::new(1.3e-3, -0.4e-3), C::new(-0.2e-3, 0.9e-3));
        for el in series_range() {
            let (w, h) = (el.w, el.h);
            let (_, n_end) = el.interpolate_trig(ua, ub, h);
            for k in 0..=10 {
                let t = h * f64::from(k) / 10.0;
                let (us, ns) = el.interpolate(ua, ub, t);
                let (ut, nt) = el.interpolate_trig(ua, ub, t);
                assert!(
                    (us - ut).norm() <= 1e-13 * ua.norm(),
                    "{w} {h} {t}: {us} vs {ut}"
                );
                assert!(
                    (ns - nt).norm() <= 1e-11 * n_end.norm(),
                    "{w} {h} {t}: {ns} vs {nt}"
                );
            }
            // The ends reproduce the nodal values and the end forces.
            let (u0, n0) = el.interpolate(ua, ub, 0.0);
            let (u1, n1) = el.interpolate(ua, ub, h);
            let (fa, fb) = el.end_forces(ua, ub);
            assert!((u0 - ua).norm() <= 1e-15 && (u1 - ub).norm() <= 1e-15);
            assert!((n0 - fa).norm() <= 1e-12 * fa.norm() && (n1 - fb).norm() <= 1e-12 * fb.norm());
        }
    }

    #[test]
    fn fast_sin_cos_matches_the_library() {
        for z in [
            C::new(0.3, 1e-9),
            C::new(-2.0, 0.7),
            C::new(100.0, 4.9),
            C::new(1e-7, 1e-7),
        ] {
            let (s, c) = sin_cos(z);
            assert!((s - z.sin()).norm() <= 1e-14 * z.sin().norm().max(1e-300));
            assert!((c - z.cos()).norm() <= 1e-14 * z.cos().norm());
        }
    }

    #[test]
    fn exp_i_matches_the_library() {
        for z in [
            C::new(0.3, 5.0),
            C::new(-2.0, 7.5),
            C::new(100.0, 40.0),
            C::new(1e-7, 700.0),
            C::new(3.0, 0.0),
        ] {
            let want = (C::i() * z).exp();
            let got = exp_i(z);
            assert!(
                (got - want).norm() <= 4e-16 * want.norm(),
                "{z}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn estrin_matches_horner_over_the_series_disc() {
        // Every length the builds use, at points over |w| ≤ 1, on the element series and
        // the interpolation's (alternating signs, fast decay).
        let mut worst = 0.0f64;
        for k in 0..200 {
            let r = f64::from(k % 20 + 1) / 20.0;
            let phase = 0.37 * f64::from(k);
            let w = C::from_polar(r, phase);
            for coef in [
                &ZCOT[..],
                &ZCSC[..],
                &ZCOT_D[..],
                &ZCSC_D[..],
                &SINC[..],
                &COS[..],
            ] {
                for n in [4, 5, 6, 7, 8, 9, 10, 11, 12, 17, 18] {
                    if n > coef.len() {
                        continue;
                    }
                    let (e, _) = series2(coef, coef, n, w);
                    let h = horner(&coef[..n], w);
                    let size: f64 = coef[..n]
                        .iter()
                        .enumerate()
                        .map(|(i, c)| c.abs() * r.powi(i as i32))
                        .sum();
                    worst = worst.max((e - h).norm() / size);
                }
            }
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst {worst:e}");
    }

    #[test]
    fn series_entries_match_the_trigonometric_form() {
        // Both sides of SERIES_LIMIT: from a light (|w| ≈ 5e-3) to a stuck element.
        for (c, h) in [
            (0.0, 3.0),
            (50.0, 3.0),
            (5e3, 3.0),
            (2e5, 3.0),
            (5.5e5, 3.3),
            (0.0, 25.0),
        ] {
            let el = BarElement::new(7e8, 26.0, c, 119.0, h);
            let z = el.kappa() * h;
            let (cot, csc) = cot_csc(z);
            let (k11, k12) = (el.kappa() * 7e8 * cot, -el.kappa() * 7e8 * csc);
            assert!(
                (el.k11 - k11).norm() <= 1e-13 * k11.norm(),
                "c={c} h={h}: {} vs {k11}",
                el.k11
            );
            assert!(
                (el.k12 - k12).norm() <= 1e-13 * k12.norm(),
                "c={c} h={h}: {} vs {k12}",
                el.k12
            );
        }
    }

    #[test]
    fn algebraic_square_root_matches_the_library() {
        for v in [
            C::new(3.0, -4.0),
            C::new(-3.0, -4.0),
            C::new(-3.0, 4.0),
            C::new(2.0, 0.0),
            C::new(-2.0, 0.0),
            C::new(1e-9, -1e3),
            C::new(0.0, 0.0),
        ] {
            let mut want = v.sqrt();
            if want.im < 0.0 {
                want = -want;
            }
            let got = sqrt_upper(v);
            assert!(
                (got - want).norm() <= 1e-15 * (1.0 + want.norm()),
                "{v}: {got} vs {want}"
            );
            assert!(got.im >= 0.0);
        }
    }

    #[test]
    fn extreme_damping_stays_finite() {
        let el = BarElement::new(7e8, 26.0, 1e12, 119.0, 1000.0);
        assert!(el.k11.is_finite() && el.k12.is_finite());
        let (u, n) = el.interpolate(C::new(1.0, 0.0), C::new(1.0, 0.0), 500.0);
        assert!(u.is_finite() && n.is_finite());
        assert!(u.norm() < 1e-100);
    }

    #[test]
    fn interpolation_reproduces_end_values_and_forces() {
        let el = BarElement::new(7e8, 26.0, 50.0, 119.0, 3.0);
        let (ua, ub) = (C::new(1e-3, 2e-4), C::new(-3e-4, 5e-4));
        let (u0, n0) = el.interpolate(ua, ub, 0.0);
        let (u1, n1) = el.interpolate(ua, ub, 3.0);
        let (fa, fb) = el.end_forces(ua, ub);
        assert_relative_eq!((u0 - ua).norm(), 0.0, epsilon = 1e-15);
        assert_relative_eq!((u1 - ub).norm(), 0.0, epsilon = 1e-15);
        assert_relative_eq!((n0 - fa).norm() / fa.norm(), 0.0, epsilon = 1e-10);
        assert_relative_eq!((n1 - fb).norm() / fb.norm(), 0.0, epsilon = 1e-10);
    }

    #[test]
    fn undamped_entries_match_the_complex_element() {
        let (k11, k12, j0) = undamped_entries(7e8, 26.0, 119.0, 300.0);
        let el = BarElement::new(7e8, 26.0, 0.0, 119.0, 300.0);
        assert_relative_eq!(k11, el.k11.re, max_relative = 1e-9);
        assert_relative_eq!(k12, el.k12.re, max_relative = 1e-9);
        // kh = 119·sqrt(26/7e8)·300 ≈ 6.88 rad: two clamped modes (π, 2π) below.
        assert_eq!(j0, 2);
    }
}
