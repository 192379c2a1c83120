//! Rays through a sound-speed profile for [`LANES`] soundings at once: the
//! single-apex launch, the ray origin and the constant-gradient trace of
//! interchange §4 (`wobble_beam::trace_constant_gradient`), written as
//! branch-free arithmetic on structure-of-arrays blocks, the lanes stepping
//! through the layers in lockstep, two layers per pass as two independent
//! chains of arithmetic (a lane that has used up its travel time waits,
//! masked, for the others).
//!
//! It computes what the library computes, with these changes that do not
//! change the result beyond rounding:
//! - one formula for every layer: a layer of zero gradient (above the first
//!   and below the last profile point, or between equal speeds) is the
//!   limit `g → 0` of the constant-gradient formulas, which the library's
//!   cancellation-free forms reach exactly (`q = 0`, `e^{gτ} = 1`), where
//!   the library takes a branch of its own;
//! - `ln(1 + q)/q` as `(2/(2 + q))·atanh(s)/s`, `s = q/(2 + q)`, and
//!   `(e^x − 1)/x`, by series ([`atanh_over_x_series`](crate::series::atanh_over_x_series),
//!   [`exp_m1_over_x_series`](crate::series::exp_m1_over_x_series)) within a few ulp of libm's `atanh`, `ln_1p`
//!   and `exp_m1` (property-tested), with `s` formed from the layer's
//!   speeds so that a layer costs one square root and two divisions; and
//!   `cos β` at a layer's top is the one computed at the bottom of the
//!   layer above (the same expression of the same speed);
//! - the derivatives of [`profile_block`] (the chain of
//!   `wobble_beam::profile_sounding_with_tangents`) in the same pass.
//!
//! A lane the series cannot vouch for (`|s|` or `|gτ|` beyond their
//! ranges), a ray that turns or cones that do not meet flag the lane: the
//! caller recomputes it on the scalar path (the library), which also
//! reports what went wrong.

use crate::series::{ATANH_SERIES_MAX, EXP_M1_SERIES_MAX, atanh_over_x_series, exp_m1_over_x_series};
use crate::straight_lanes::{BlockOutputs, EXACT_PARAMETERS, LANES, Lanes};
use wobble_beam::{RayOrigin, SoundSpeedProfile};

/// A profile laid out as the layers the trace walks: layer `k` is the one
/// whose bottom is profile point `k` (the library's "next point below"),
/// layer 0 the constant speed above the first point, layer `n` the
/// constant speed below the last.
#[derive(Debug, Clone)]
pub(crate) struct Layers {
    profile: SoundSpeedProfile,
    /// Per layer: bottom depth, speed there, gradient (and padding), so
    /// that a lane's three loads share a cache line.
    table: Vec<[f64; 4]>,
}

impl Layers {
    /// Heap bytes held (the layer table and the profile's two columns).
    pub(crate) fn heap_bytes(&self) -> usize {
        self.table.capacity() * std::mem::size_of::<[f64; 4]>()
            + 2 * self.profile.depths_m().len() * std::mem::size_of::<f64>()
    }

    /// The layers of `profile`, with the library's gradients, and runs of
    /// layers of zero gradient (the library's `|g| < 1e-12`) merged into
    /// one: vendor profiles record speeds to 0.1 m/s, so equal speeds in a
    /// row are common (on the Kongsberg sample files 40–80 % of the layers
    /// in the top 60 m), and a ray crosses a run of them as one layer of
    /// constant speed, the same up to rounding.
    pub(crate) fn new(profile: &SoundSpeedProfile) -> Self {
        let (d, c) = (profile.depths_m(), profile.speeds_ms());
        let n = d.len();
        let mut table: Vec<[f64; 4]> = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let row = if k == n {
                [f64::INFINITY, c[n - 1], 0.0, 0.0]
            } else if k == 0 {
                [d[0], c[0], 0.0, 0.0]
            } else {
                let g = (c[k] - c[k - 1]) / (d[k] - d[k - 1]);
                [d[k], c[k], if g.abs() < 1e-12 { 0.0 } else { g }, 0.0]
            };
            match table.last_mut() {
                // A constant layer below a constant layer: one layer.
                Some(above) if above[2] == 0.0 && row[2] == 0.0 => *above = row,
                _ => table.push(row),
            }
        }
        Self {
            profile: profile.clone(),
            table,
        }
    }

    /// The profile's speed at `z` (finite), exactly as
    /// `SoundSpeedProfile::speed_at` gives it, finding the profile interval
    /// by walking from `hint` (left at the interval found): the lanes of a
    /// block start at nearly the same depth, so the walk is a step or none.
    #[inline(always)]
    pub(crate) fn speed_at_from(&self, z: f64, hint: &mut usize) -> f64 {
        let (d, c) = (self.profile.depths_m(), self.profile.speeds_ms());
        let n = d.len();
        if z <= d[0] {
            return c[0];
        }
        if z >= d[n - 1] {
            return c[n - 1];
        }
        // The last i with d[i] ≤ z (the library's partition point − 1).
        let mut i = (*hint).min(n - 2);
        while i + 1 < n - 1 && d[i + 1] <= z {
            i += 1;
        }
        while i > 0 && d[i] > z {
            i -= 1;
        }
        *hint = i;
        let w = (z - d[i]) / (d[i + 1] - d[i]);
        c[i] + w * (c[i + 1] - c[i])
    }

    /// The first layer whose bottom is below `z` (finite), walking from
    /// `hint` (left there).
    #[inline(always)]
    pub(crate) fn layer_below_from(&self, z: f64, hint: &mut usize) -> usize {
        let t = &self.table;
        // The last row's bottom is infinite: the first walk ends there.
        let mut k = (*hint).min(t.len() - 1);
        while k + 1 < t.len() && t[k][0] <= z {
            k += 1;
        }
        while k > 0 && t[k - 1][0] > z {
            k -= 1;
        }
        *hint = k;
        k
    }

    /// Layers held (after merging).
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.table.len()
    }

    /// The profile.
    pub(crate) fn profile(&self) -> &SoundSpeedProfile {
        &self.profile
    }
}

/// Per-lane inputs of a launch: the two array poses and the steering sines.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LaunchInputs {
    pub(crate) tx: [Lanes; 3],
    pub(crate) tx_axis: [Lanes; 3],
    pub(crate) rx: [Lanes; 3],
    pub(crate) rx_axis: [Lanes; 3],
    pub(crate) sin_tx: Lanes,
    pub(crate) sin_rx: Lanes,
    /// One-way travel time, s.
    pub(crate) one_way_s: Lanes,
}

/// How each lane's poses move with the parameters that have exact
/// derivatives (Δx, Δy, κ, ρ: the order of `straight_lanes::Derivatives`): for
/// each, the rates of the tx centre, tx axis, rx centre and rx axis (x, y,
/// z), as `wobble_beam::PoseTangent` has them.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LaunchTangents {
    pub(crate) d: [[[Lanes; 3]; 4]; EXACT_PARAMETERS],
}

/// ∂P/∂(Δx, Δy, κ, ρ) per lane (x, y, z).
pub(crate) type PositionDerivatives = [[Lanes; 3]; EXACT_PARAMETERS];

/// The bistatic offset `δ` of one lane and its 3×3 system (`d = O_tx − O_rx`,
/// `t̂`, `r̂`, `r̂ × u`, `u × t̂`, `δ`, the determinant), as
/// `wobble_beam::RayOrigin` documents it.
type Offset = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], [f64; 3], [f64; 3], f64);

/// One lane's launch: the single-apex direction `u`, the ray origin, the
/// horizontal direction and `|u_h|`, and whether the cones fail to meet
/// downwards.
#[derive(Debug, Clone, Copy)]
struct Launch {
    u: [f64; 3],
    origin: [f64; 3],
    /// The bistatic origin's offset and its system, where it is applied.
    offset: Option<Offset>,
    sin_vertical: f64,
    bad: bool,
}

/// Lane `l`'s launch (as `wobble_beam::single_apex_direction` and
/// `wobble_beam::RayOrigin::origin_m`).
#[inline(always)]
fn launch_lane(b: &LaunchInputs, l: usize, origin: RayOrigin) -> Launch {
    let at = [b.tx_axis[0][l], b.tx_axis[1][l], b.tx_axis[2][l]];
    let ar = [b.rx_axis[0][l], b.rx_axis[1][l], b.rx_axis[2][l]];
    let (st, sr) = (b.sin_tx[l], b.sin_rx[l]);
    // Single-apex direction.
    let g = dot(at, ar);
    let one_minus_g2 = 1.0 - g * g;
    let mut bad = !(one_minus_g2 > 1e-12);
    let alpha = (st - g * sr) / one_minus_g2;
    let beta = (sr - g * st) / one_minus_g2;
    let in_plane = alpha * alpha + beta * beta + 2.0 * alpha * beta * g;
    let gamma2 = (1.0 - in_plane) / one_minus_g2;
    bad |= !(gamma2 >= 0.0);
    let gamma = gamma2.max(0.0).sqrt();
    let normal = cross(at, ar);
    let u1z = alpha * at[2] + beta * ar[2] + gamma * normal[2];
    let u2z = alpha * at[2] + beta * ar[2] - gamma * normal[2];
    let sign = if u1z >= u2z { gamma } else { -gamma };
    let mut u = [0.0; 3];
    for k in 0..3 {
        u[k] = alpha * at[k] + beta * ar[k] + sign * normal[k];
    }
    bad |= !(u[2] > 0.0);
    // Origin: the midpoint, or the midpoint plus the bistatic offset.
    let ot = [b.tx[0][l], b.tx[1][l], b.tx[2][l]];
    let or = [b.rx[0][l], b.rx[1][l], b.rx[2][l]];
    let mut o = [0.0; 3];
    for k in 0..3 {
        o[k] = 0.5 * (ot[k] + or[k]);
    }
    let mut offset = None;
    if origin == RayOrigin::BistaticOffset {
        let d = [ot[0] - or[0], ot[1] - or[1], ot[2] - or[2]];
        let (atu, aru) = (dot(at, u), dot(ar, u));
        let t = [at[0] - atu * u[0], at[1] - atu * u[1], at[2] - atu * u[2]];
        let r = [ar[0] - aru * u[0], ar[1] - aru * u[1], ar[2] - aru * u[2]];
        let ru = cross(r, u);
        let ut = cross(u, t);
        let det = dot(t, ru);
        let (dt, dr) = (0.5 * dot(d, t), 0.5 * dot(d, r));
        let inv = 1.0 / det;
        let mut delta = [0.0; 3];
        let mut finite = true;
        for k in 0..3 {
            delta[k] = (dt * ru[k] - dr * ut[k]) * inv;
            finite &= delta[k].is_finite();
        }
        let keep = det.abs() > 1e-9 && finite;
        for k in 0..3 {
            o[k] += if keep { delta[k] } else { 0.0 };
        }
        // Where the offset is kept at zero it does not move.
        if keep && delta != [0.0; 3] {
            offset = Some((d, t, r, ru, ut, delta, det));
        }
    }
    Launch {
        u,
        origin: o,
        offset,
        sin_vertical: (u[0] * u[0] + u[1] * u[1]).sqrt(),
        bad,
    }
}

/// Traces every lane of `b` through `layers` from `origin` (see the module
/// docs): positions in `out`'s `x`, `y`, `z`, lanes to redo in its
/// `flagged` (lanes already flagged are left as they are). With
/// `tangents`, also the derivatives of the positions along them (the chain
/// of `wobble_beam::profile_sounding_with_tangents`: launch, origin,
/// Snell constant and horizontal direction, trace sensitivities); a lane
/// where they are not defined (a vertical launch, tangent cones) is
/// flagged.
#[inline(always)]
pub(crate) fn profile_block(
    layers: &Layers,
    sound_speed_at_arrays_ms: f64,
    origin: RayOrigin,
    b: &LaunchInputs,
    tangents: Option<(&LaunchTangents, &mut PositionDerivatives)>,
    out: &mut BlockOutputs,
) {
    let mut start = [[0.0; LANES]; 3];
    let mut dir = [[0.0; LANES]; 2];
    let mut snell = [0.0; LANES];
    for l in 0..LANES {
        let launch = launch_lane(b, l, origin);
        let sin_vertical = launch.sin_vertical;
        let inv_sin = if sin_vertical > 0.0 { 1.0 / sin_vertical } else { 0.0 };
        dir[0][l] = launch.u[0] * inv_sin;
        dir[1][l] = launch.u[1] * inv_sin;
        snell[l] = sin_vertical / sound_speed_at_arrays_ms;
        for k in 0..3 {
            start[k][l] = launch.origin[k];
        }
        out.flagged[l] |= launch.bad;
    }
    let Some((tangents, result)) = tangents else {
        let (horizontal, depth, _) = trace_block::<false>(layers, &start[2], &snell, &b.one_way_s, &mut out.flagged);
        for l in 0..LANES {
            out.x[l] = start[0][l] + horizontal[l] * dir[0][l];
            out.y[l] = start[1][l] + horizontal[l] * dir[1][l];
            out.z[l] = depth[l];
        }
        return;
    };
    let (horizontal, depth, s) = trace_block::<true>(layers, &start[2], &snell, &b.one_way_s, &mut out.flagged);
    for l in 0..LANES {
        out.x[l] = start[0][l] + horizontal[l] * dir[0][l];
        out.y[l] = start[1][l] + horizontal[l] * dir[1][l];
        out.z[l] = depth[l];
    }
    for l in 0..LANES {
        let launch = launch_lane(b, l, origin);
        let u = launch.u;
        let at = [b.tx_axis[0][l], b.tx_axis[1][l], b.tx_axis[2][l]];
        let ar = [b.rx_axis[0][l], b.rx_axis[1][l], b.rx_axis[2][l]];
        let (bu, ua) = (cross(ar, u), cross(u, at));
        let det_u = dot(at, bu);
        let mut defined = launch.sin_vertical > 1e-9 && det_u.abs() > 1e-12;
        let inv_det_u = 1.0 / det_u;
        let inv_sin = 1.0 / launch.sin_vertical;
        let direction = [dir[0][l], dir[1][l]];
        for (q, rates) in tangents.d.iter().enumerate() {
            let v = |w: usize| [rates[w][0][l], rates[w][1][l], rates[w][2][l]];
            let (d_tx, d_tx_axis, d_rx, d_rx_axis) = (v(0), v(1), v(2), v(3));
            // a_tx·du = −u·da_tx, a_rx·du = −u·da_rx, u·du = 0.
            let (r1, r2) = (-dot(u, d_tx_axis), -dot(u, d_rx_axis));
            let mut du = [0.0; 3];
            let mut d_origin = [0.0; 3];
            for k in 0..3 {
                du[k] = (r1 * bu[k] + r2 * ua[k]) * inv_det_u;
                d_origin[k] = 0.5 * (d_tx[k] + d_rx[k]);
            }
            if let Some((d, t, r, ru, ut, delta, det)) = launch.offset {
                // N dδ = db − dN δ, rows t̂, r̂, u.
                let dd = [d_tx[0] - d_rx[0], d_tx[1] - d_rx[1], d_tx[2] - d_rx[2]];
                let (ta, ra) = (dot(d_tx_axis, u) + dot(at, du), dot(d_rx_axis, u) + dot(ar, du));
                let (atu, aru) = (dot(at, u), dot(ar, u));
                let mut dt = [0.0; 3];
                let mut dr = [0.0; 3];
                for k in 0..3 {
                    dt[k] = d_tx_axis[k] - ta * u[k] - atu * du[k];
                    dr[k] = d_rx_axis[k] - ra * u[k] - aru * du[k];
                }
                let e1 = 0.5 * (dot(dd, t) + dot(d, dt)) - dot(dt, delta);
                let e2 = -0.5 * (dot(dd, r) + dot(d, dr)) - dot(dr, delta);
                let e3 = -dot(du, delta);
                let tr = cross(t, r);
                let inv = 1.0 / det;
                for k in 0..3 {
                    d_origin[k] += (e1 * ru[k] + e2 * ut[k] + e3 * tr[k]) * inv;
                }
            }
            let d_sin_vertical = direction[0] * du[0] + direction[1] * du[1];
            let d_dir = [
                (du[0] - direction[0] * d_sin_vertical) * inv_sin,
                (du[1] - direction[1] * d_sin_vertical) * inv_sin,
            ];
            let dp = d_sin_vertical / sound_speed_at_arrays_ms;
            let dx = s.d_horizontal_d_start[l] * d_origin[2] + s.d_horizontal_d_snell[l] * dp;
            let dz = s.d_depth_d_start[l] * d_origin[2] + s.d_depth_d_snell[l] * dp;
            let value = [
                d_origin[0] + dx * direction[0] + horizontal[l] * d_dir[0],
                d_origin[1] + dx * direction[1] + horizontal[l] * d_dir[1],
                dz,
            ];
            for k in 0..3 {
                defined &= value[k].is_finite();
                result[q][k][l] = value[k];
            }
        }
        out.flagged[l] |= !defined;
    }
}

#[inline(always)]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The trace ends' sensitivities per lane (see
/// `wobble_beam::trace_constant_gradient_with_sensitivity`).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TraceSensitivities {
    pub(crate) d_horizontal_d_start: Lanes,
    pub(crate) d_horizontal_d_snell: Lanes,
    pub(crate) d_depth_d_start: Lanes,
    pub(crate) d_depth_d_snell: Lanes,
}

/// The constant-gradient trace of every lane from depth `z0` with Snell
/// constant `p` for one-way time `tau` (`wobble_beam::trace_constant_gradient`
/// in lockstep): horizontal distance and end depth, and with `SENSITIVITY`
/// their derivatives in `z0` and `p` (the integral `I = ∫ c/cos³β dz` is
/// summed layer by layer alongside); lanes that cannot be vouched for are
/// flagged.
#[inline(always)]
pub(crate) fn trace_block<const SENSITIVITY: bool>(
    layers: &Layers,
    z0: &Lanes,
    p: &Lanes,
    tau: &Lanes,
    flagged: &mut [bool; LANES],
) -> (Lanes, Lanes, TraceSensitivities) {
    let mut z = [0.0; LANES];
    let mut c = [0.0; LANES];
    let mut cos_a = [0.0; LANES];
    let mut x = [0.0; LANES];
    let mut remaining = [0.0; LANES];
    let mut next = [0usize; LANES];
    let mut active = [false; LANES];
    // Where the walks for the start speed and layer begin: the first lane's
    // by binary search, the others from the lane before.
    let (mut speed_hint, mut layer_hint) = (0usize, 0usize);
    for l in 0..LANES {
        // Start depth, speed and layer as the library finds them.
        let ok = z0[l].is_finite() && p[l].is_finite() && tau[l].is_finite() && tau[l] >= 0.0;
        let zl = if ok { z0[l] } else { 0.0 };
        z[l] = zl;
        if l == 0 {
            speed_hint = layers
                .profile
                .depths_m()
                .partition_point(|&d| d <= zl)
                .saturating_sub(1);
            layer_hint = layers.table.partition_point(|row| row[0] <= zl);
        }
        c[l] = layers.speed_at_from(zl, &mut speed_hint);
        // The first layer whose bottom is below z (the library's next
        // profile point below z, or the merged run holding it).
        next[l] = layers.layer_below_from(zl, &mut layer_hint);
        remaining[l] = tau[l];
        flagged[l] |= !ok;
        active[l] = !flagged[l];
    }
    let mut pp = [0.0; LANES];
    for l in 0..LANES {
        pp[l] = p[l].abs();
        let cos_a2 = 1.0 - pp[l] * pp[l] * c[l] * c[l];
        flagged[l] |= !(cos_a2 > 0.0);
        cos_a[l] = cos_a2.max(0.0).sqrt();
        active[l] &= cos_a2 > 0.0;
    }
    let (c_start, cos_start) = (c, cos_a);
    let mut integral = [0.0; LANES];
    // The gradient of the layer each lane ends in.
    let mut end_g = [0.0; LANES];
    // Two layers per pass, as two independent chains of square root,
    // divisions and series in one lane loop (the second layer's top is the
    // first's bottom, which does not depend on the first's time), then the
    // sums of both in order, then the walk two layers down. The sums are
    // those of one layer per pass, in the same order.
    let table = layers.table.as_slice();
    let last = table.len() - 1;
    // The top of the layer each lane ends in: depth, speed, cos β.
    let (mut end_z, mut end_c, mut end_cos) = (z, c, cos_a);
    for _ in 0..table.len().div_ceil(2) {
        if !active.iter().any(|a| *a) {
            break;
        }
        let mut bottom = [[0.0; LANES]; 2];
        let mut c_b = [[0.0; LANES]; 2];
        let mut g = [[0.0; LANES]; 2];
        for l in 0..LANES {
            let k = next[l].min(last);
            let k2 = (k + 1).min(last);
            let (first, second) = (table[k], table[k2]);
            bottom[0][l] = first[0];
            bottom[1][l] = second[0];
            // Below the last point the library keeps the current speed.
            c_b[0][l] = if k == last { c[l] } else { first[1] };
            c_b[1][l] = if k2 == last { c_b[0][l] } else { second[1] };
            g[0][l] = first[2];
            g[1][l] = second[2];
        }
        let mut cos_b = [[0.0; LANES]; 2];
        let mut ratio = [[0.0; LANES]; 2];
        let mut dz_layer = [[0.0; LANES]; 2];
        let mut t_layer = [[0.0; LANES]; 2];
        let mut bad = [[false; LANES]; 2];
        // Each layer's share of I = ∫ c/cos³β dz (for the sensitivities).
        let mut share = [[0.0; LANES]; 2];
        for l in 0..LANES {
            let p = pp[l];
            // (Called twice rather than in a loop, so that the lane loop
            // stays the one that is vectorised.)
            let layer = |top: f64, c_a: f64, ca: f64, bottom: f64, c_b: f64| {
                let cos_b2 = 1.0 - p * p * c_b * c_b;
                let cb = cos_b2.max(0.0).sqrt();
                (cos_b2, cb, bottom - top, c_a, ca, c_b)
            };
            let time = |(cos_b2, cb, dz, c_a, ca, c_b): (f64, f64, f64, f64, f64, f64)| {
                // The library's t = ln[(c_b/c)(1 + cos_a)/(1 + cos_b)]/g
                // = Δz·B/(c(1 + cos_b))·ln(1 + q)/q, q = (c_b − c)·B/(c(1 + cos_b)),
                // with ln(1 + q)/q = (2/(2 + q))·atanh(s)/s and
                // s = q/(2 + q) = (c_b − c)·B/N, N = 2c(1 + cos_b) + (c_b − c)·B:
                // t = 2Δz·B/N·atanh(s)/s, one division.
                let r = (c_b + c_a) / (ca + cb);
                let bb = (1.0 + ca) + c_a * p * p * r;
                let rise = (c_b - c_a) * bb;
                let inv_n = 1.0 / (2.0 * c_a * (1.0 + cb) + rise);
                let s = rise * inv_n;
                let series_ok = s.abs() <= ATANH_SERIES_MAX;
                let s = if series_ok { s } else { 0.0 };
                let t = 2.0 * dz * bb * inv_n * atanh_over_x_series(s * s);
                (cb, r, dz, t, !(cos_b2 > 0.0) | !series_ok)
            };
            let a = layer(z[l], c[l], cos_a[l], bottom[0][l], c_b[0][l]);
            let first = time(a);
            let b = layer(bottom[0][l], c_b[0][l], first.0, bottom[1][l], c_b[1][l]);
            let second = time(b);
            (cos_b[0][l], ratio[0][l], dz_layer[0][l], t_layer[0][l], bad[0][l]) = first;
            (cos_b[1][l], ratio[1][l], dz_layer[1][l], t_layer[1][l], bad[1][l]) = second;
            if SENSITIVITY {
                share[0][l] = first.2 * first.1 / (cos_a[l] * first.0);
                share[1][l] = second.2 * second.1 / (first.0 * second.0);
            }
        }
        // The sums, layer by layer.
        for h in 0..2 {
            for l in 0..LANES {
                let (on, rem) = (active[l], remaining[l]);
                let (top_z, top_c, top_cos) = if h == 0 {
                    (z[l], c[l], cos_a[l])
                } else {
                    (bottom[0][l], c_b[0][l], cos_b[0][l])
                };
                let ends = t_layer[h][l] >= rem;
                // A ray turning in a layer it enters (an error of the
                // library's), or a series out of range, flags the lane.
                flagged[l] |= on & bad[h][l];
                let finish = on & ends;
                end_g[l] = if finish { g[h][l] } else { end_g[l] };
                end_z[l] = if finish { top_z } else { end_z[l] };
                end_c[l] = if finish { top_c } else { end_c[l] };
                end_cos[l] = if finish { top_cos } else { end_cos[l] };
                let go_on = on & !ends & !flagged[l];
                if SENSITIVITY {
                    integral[l] = if go_on { integral[l] + share[h][l] } else { integral[l] };
                }
                x[l] = if go_on {
                    x[l] + pp[l] * dz_layer[h][l] * ratio[h][l]
                } else {
                    x[l]
                };
                remaining[l] = if go_on { rem - t_layer[h][l] } else { rem };
                active[l] = go_on;
            }
        }
        // The walk, two layers down.
        (z, c, cos_a) = (bottom[1], c_b[1], cos_b[1]);
        for k in next.iter_mut() {
            *k += 2;
        }
    }
    // The end inside the last layer (a lane still active has run out of
    // layers, which cannot happen as the last layer has no bottom; it is
    // flagged all the same).
    let mut out_x = [0.0; LANES];
    let mut out_z = [0.0; LANES];
    let mut s = TraceSensitivities::default();
    for l in 0..LANES {
        flagged[l] |= active[l];
        let (p, c_a, ca, rem, g) = (pp[l], end_c[l], end_cos[l], remaining[l], end_g[l]);
        let gt = g * rem;
        let exp_ok = gt.abs() <= EXP_M1_SERIES_MAX;
        flagged[l] |= !exp_ok;
        let em1 = exp_m1_over_x_series(if exp_ok { gt } else { 0.0 });
        let u = 1.0 + gt * em1;
        let a = 1.0 + ca;
        let dz = c_a * (rem * em1) * (a * (u + 1.0) - 2.0 * u) / (a + u * u * (2.0 - a));
        let c_end = c_a + g * dz;
        let cos_end = (1.0 - p * p * c_end * c_end).max(0.0).sqrt();
        let ratio = (c_end + c_a) / (ca + cos_end);
        out_x[l] = x[l] + p * dz * ratio;
        out_z[l] = end_z[l] + dz;
        if SENSITIVITY {
            let i = integral[l] + dz * ratio / (ca * cos_end);
            let start = c_start[l] * cos_start[l];
            s.d_horizontal_d_start[l] = p * (c_end - c_start[l]) * (c_end + c_start[l]) / start;
            s.d_horizontal_d_snell[l] = i * cos_end * cos_end;
            s.d_depth_d_start[l] = c_end * cos_end / start;
            s.d_depth_d_snell[l] = -c_end * cos_end * p * i;
        }
    }
    (out_x, out_z, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Runs of equal speeds become one layer each (and the constant speed
    /// above the first point joins a run that starts there).
    #[test]
    fn constant_runs_are_merged() {
        let profile = SoundSpeedProfile::new(
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0],
            vec![1500.0, 1500.0, 1500.0, 1499.0, 1499.0, 1499.0, 1498.0, 1498.0],
        )
        .expect("valid");
        // Above 0 + [0, 2] | [2, 3] | [3, 5] | [5, 6] | [6, 7] + below 7.
        assert_eq!(Layers::new(&profile).len(), 5);
    }

    proptest! {
        /// The walks from any hint find what the library's binary searches
        /// find, bit for bit: the start speed and the layer below.
        #[test]
        fn walks_from_a_hint_equal_the_binary_searches(
            z in -5.0f64..500.0,
            speed_hint in 0usize..20,
            layer_hint in 0usize..20,
        ) {
            let profile = SoundSpeedProfile::new(
                vec![0.5, 2.0, 5.0, 10.0, 12.0, 14.0, 30.0, 120.0, 400.0],
                vec![1510.0, 1508.0, 1508.0, 1508.0, 1500.0, 1490.0, 1490.0, 1492.0, 1488.0],
            ).expect("valid");
            let layers = Layers::new(&profile);
            let mut h = speed_hint;
            prop_assert_eq!(layers.speed_at_from(z, &mut h).to_bits(), profile.speed_at(z).to_bits());
            let mut h = layer_hint;
            prop_assert_eq!(layers.layer_below_from(z, &mut h), layers.table.partition_point(|row| row[0] <= z));
        }
    }

    proptest! {
        /// The lockstep trace equals the library's, lane by lane, through
        /// profiles with gradient and constant layers, and flags exactly
        /// nothing on ordinary rays.
        #[test]
        fn trace_block_equals_the_library(
            z0 in proptest::array::uniform8(0.0f64..12.0),
            angle in proptest::array::uniform8(0.0f64..1.1),
            tau in proptest::array::uniform8(0.001f64..0.15),
            dense in proptest::bool::ANY,
        ) {
            let profile = if dense {
                // 0.1 m/s steps, as a vendor profile records them: many
                // layers of zero gradient.
                let depths: Vec<f64> = (0..300).map(|k| k as f64 * 0.4).collect();
                let speeds = depths.iter().map(|d| ((1510.0 - 0.2 * d + 3.0 * (d / 7.0).sin()) * 10.0f64).round() / 10.0).collect();
                SoundSpeedProfile::new(depths, speeds).expect("valid")
            } else {
                SoundSpeedProfile::new(
                    vec![2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0],
                    vec![1510.0, 1508.0, 1500.0, 1496.0, 1490.0, 1492.0, 1488.0],
                ).expect("valid")
            };
            let layers = Layers::new(&profile);
            let mut p = [0.0; LANES];
            for l in 0..LANES {
                p[l] = angle[l].sin() / 1505.0;
            }
            let mut flagged = [false; LANES];
            let (x, z, _) = trace_block::<false>(&layers, &z0, &p, &tau, &mut flagged);
            for l in 0..LANES {
                let lib = wobble_beam::trace_constant_gradient(&profile, z0[l], p[l], tau[l]);
                match lib {
                    Ok(end) => {
                        prop_assert!(!flagged[l], "lane {l} flagged");
                        prop_assert!((x[l] - end.horizontal_m).abs() <= 1e-11 * (1.0 + end.horizontal_m.abs()), "{} vs {}", x[l], end.horizontal_m);
                        prop_assert!((z[l] - end.depth_m).abs() <= 1e-11 * (1.0 + end.depth_m.abs()), "{} vs {}", z[l], end.depth_m);
                    }
                    Err(_) => prop_assert!(flagged[l]),
                }
            }
        }
    }

    /// Level-frame axes of a tx array along x and an rx array along y
    /// (tilted by `mount_roll`) under attitude (`r`, `p`, `h`).
    fn axes(r: f64, p: f64, h: f64, mount_roll: f64) -> ([f64; 3], [f64; 3]) {
        let att = wobble_frames::Attitude::new(r, p, h).r_level_from_vessel();
        let rx = wobble_frames::Mount::new(mount_roll, 0.0, 0.0).r_vessel_from_array();
        let (a, b) = (att.apply(glam::DVec3::X), att.apply(rx.apply(glam::DVec3::Y)));
        (a.to_array(), b.to_array())
    }

    proptest! {
        /// A block's positions and derivatives equal the library's
        /// `sounding_position_from_sines` and `profile_sounding_with_tangents`
        /// lane by lane, for both origins (random poses, steering and
        /// rates; rotation rates of the axes).
        #[test]
        fn profile_block_equals_the_library(
            att in proptest::array::uniform8((-0.2f64..0.2, -0.1f64..0.1, -3.2f64..3.2)),
            mount_roll in -0.6f64..0.6,
            sep in proptest::array::uniform8((-0.5f64..0.5, -0.5f64..0.5, -0.2f64..0.2)),
            steer in proptest::array::uniform8((-0.15f64..0.15, -1.0f64..1.0)),
            twtt in proptest::array::uniform8(0.01f64..0.1),
            rates in proptest::collection::vec(-1.0f64..1.0, EXACT_PARAMETERS * 12 * LANES),
            offset in proptest::bool::ANY,
        ) {
            use glam::DVec3;
            let profile = SoundSpeedProfile::new(
                vec![2.0, 5.0, 10.0, 30.0, 120.0, 400.0],
                vec![1510.0, 1508.0, 1500.0, 1490.0, 1492.0, 1488.0],
            ).expect("valid");
            let layers = Layers::new(&profile);
            let origin = if offset { RayOrigin::BistaticOffset } else { RayOrigin::Midpoint };
            let c0 = 1505.0;
            let mut b = LaunchInputs::default();
            let mut tangents = LaunchTangents::default();
            let mut poses = Vec::new();
            for l in 0..LANES {
                let (a_tx, a_rx) = axes(att[l].0, att[l].1, att[l].2, mount_roll);
                let o_tx = [1.0, 2.0, 3.0];
                let o_rx = [1.0 + sep[l].0, 2.0 + sep[l].1, 3.0 + sep[l].2];
                for k in 0..3 {
                    b.tx[k][l] = o_tx[k];
                    b.tx_axis[k][l] = a_tx[k];
                    b.rx[k][l] = o_rx[k];
                    b.rx_axis[k][l] = a_rx[k];
                }
                b.sin_tx[l] = steer[l].0.sin();
                b.sin_rx[l] = steer[l].1.sin();
                b.one_way_s[l] = 0.5 * twtt[l];
                let mut lane_tangents = [wobble_beam::PoseTangent::default(); EXACT_PARAMETERS];
                for (q, t) in lane_tangents.iter_mut().enumerate() {
                    let v = |w: usize| {
                        let i = ((q * 4 + w) * LANES + l) * 3;
                        DVec3::new(rates[i], rates[i + 1], rates[i + 2])
                    };
                    *t = wobble_beam::PoseTangent {
                        tx_centre: v(0),
                        tx_axis: v(1).cross(DVec3::from_array(a_tx)),
                        rx_centre: v(2),
                        rx_axis: v(3).cross(DVec3::from_array(a_rx)),
                    };
                    for (w, vec) in [t.tx_centre, t.tx_axis, t.rx_centre, t.rx_axis].iter().enumerate() {
                        for k in 0..3 {
                            tangents.d[q][w][k][l] = vec[k];
                        }
                    }
                }
                let tx = wobble_beam::ArrayPose { centre_m: DVec3::from_array(o_tx), axis: DVec3::from_array(a_tx) };
                let rx = wobble_beam::ArrayPose { centre_m: DVec3::from_array(o_rx), axis: DVec3::from_array(a_rx) };
                poses.push((tx, rx, lane_tangents));
            }
            let mut out = BlockOutputs::default();
            let mut d = [[[0.0; LANES]; 3]; EXACT_PARAMETERS];
            profile_block(&layers, c0, origin, &b, Some((&tangents, &mut d)), &mut out);
            let mut plain = BlockOutputs::default();
            profile_block(&layers, c0, origin, &b, None, &mut plain);
            for l in 0..LANES {
                let (tx, rx, lane_tangents) = &poses[l];
                let library = wobble_beam::profile_sounding_with_tangents(
                    tx, rx, b.sin_tx[l], b.sin_rx[l], twtt[l], &profile, c0, origin, lane_tangents,
                );
                match library {
                    Ok((p, Some(dp))) => {
                        prop_assert!(!out.flagged[l] && !plain.flagged[l], "lane {l} flagged");
                        let fast = DVec3::new(out.x[l], out.y[l], out.z[l]);
                        prop_assert_eq!(fast, DVec3::new(plain.x[l], plain.y[l], plain.z[l]));
                        prop_assert!((fast - p).length() <= 1e-11 * (1.0 + p.length()), "{fast:?} vs {p:?}");
                        for (q, library) in dp.iter().enumerate() {
                            let lane = DVec3::new(d[q][0][l], d[q][1][l], d[q][2][l]);
                            prop_assert!((lane - *library).length() <= 1e-9 * (1.0 + library.length()), "{q}: {lane:?} vs {library:?}");
                        }
                    }
                    Ok((_, None)) => prop_assert!(out.flagged[l]),
                    Err(_) => prop_assert!(out.flagged[l] && plain.flagged[l]),
                }
            }
        }
    }
}

#[cfg(test)]
mod timing {
    use super::*;

    /// Rough cost of the lockstep trace per lane and layer (run with
    /// `--ignored --nocapture`).
    #[test]
    #[ignore]
    fn time_trace_block() {
        let depths: Vec<f64> = (0..200).map(|k| k as f64 * 60.0 / 199.0).collect();
        let speeds: Vec<f64> = depths.iter().map(|d| 1512.0 - 0.35 * d).collect();
        let profile = SoundSpeedProfile::new(depths, speeds).expect("valid");
        let layers = Layers::new(&profile);
        let z0 = [4.0; LANES];
        let mut p = [0.0; LANES];
        let mut tau = [0.0; LANES];
        for l in 0..LANES {
            p[l] = (0.1 + 0.08 * l as f64).sin() / 1510.0;
            tau[l] = 0.0135;
        }
        let arch = pulp::Arch::new();
        struct Op<'a>(&'a Layers, [f64; LANES], [f64; LANES], [f64; LANES]);
        impl pulp::WithSimd for Op<'_> {
            type Output = f64;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
                let mut acc = 0.0;
                for i in 0..20000 {
                    let mut flagged = [false; LANES];
                    let mut z0 = self.1;
                    z0[0] += i as f64 * 1e-9;
                    let (x, z, _) = trace_block::<false>(self.0, &z0, &self.2, &self.3, &mut flagged);
                    acc += x[0] + z[7];
                }
                acc
            }
        }
        let t = std::time::Instant::now();
        let acc = arch.dispatch(Op(&layers, z0, p, tau));
        let dt = t.elapsed().as_secs_f64();
        let mut flagged = [false; LANES];
        let (_, z, _) = trace_block::<false>(&layers, &z0, &p, &tau, &mut flagged);
        let crossed = (z[0] - 4.0) / (60.0 / 199.0);
        println!(
            "{:.1} ns per lane, {:.0} layers: {:.2} ns per lane and layer ({acc})",
            dt / (20000.0 * LANES as f64) * 1e9,
            crossed,
            dt / (20000.0 * LANES as f64 * crossed) * 1e9
        );
    }
}
