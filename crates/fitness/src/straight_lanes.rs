//! The straight-ray georeferencing of [`LANES`] soundings at once, written
//! as branch-free arithmetic on structure-of-arrays blocks so that the
//! compiler turns each lane loop into vector instructions (8 doubles per
//! instruction with AVX-512, 4 with AVX2).
//!
//! It computes exactly what the scalar path computes (corrected attitude at
//! reception, interchange §3 inverse; rx array pose; single-apex start; the
//! exact bistatic Newton solve of interchange §4) with two changes that do
//! not change the result beyond rounding:
//! - the Newton rows are scaled by |P − O_tx|, |P − O_rx| and their product
//!   (Cramer's rule is invariant to row scaling), so an iteration needs one
//!   division instead of three;
//! - Newton starts from a first-order bistatic point instead of the
//!   single-apex point at the midpoint (two iterations instead of three),
//!   and every lane of a block runs the same number of iterations.
//!
//! Anything the branch-free form cannot vouch for (an attitude step or roll
//! correction beyond the Taylor range, |sin r₁| beyond the asin series, cones
//! that do not meet or meet upwards, a path shorter than the array
//! separation, a last Newton step above the tolerance) flags the lane, and
//! the caller recomputes it on the scalar path.
//!
//! It also gives, on request, the exact derivatives of the positions with
//! respect to the lever-arm errors, yaw misalignment, roll scale and latency
//! ([`Derivatives`]), and the poses of arrays alone ([`pose_block`], for the
//! transmit events and for rays through a profile).

use crate::attitude_table::AttitudeRow;
use crate::series::{ASIN_POLY_MAX, SMALL_ANGLE_RAD, asin_poly, sin_cos_taylor};
use glam::DVec3;

/// Soundings per block.
pub(crate) const LANES: usize = 8;
/// One value per lane.
pub(crate) type Lanes = [f64; LANES];

/// What a block shares: the candidate and the installation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BlockConstants {
    pub(crate) sin_yaw: f64,
    pub(crate) cos_yaw: f64,
    /// 1/ρ − 1.
    pub(crate) inv_roll_scale_minus_one: f64,
    /// 1/ρ.
    pub(crate) inv_roll_scale: f64,
    /// Corrected rx lever arm, vessel frame, m.
    pub(crate) lever_rx: DVec3,
    /// Rx array axis in the vessel frame.
    pub(crate) rx_axis_vessel: DVec3,
    pub(crate) ref_below_waterline_m: f64,
    /// The vessel-frame axes about which a change of boresight roll, pitch
    /// and heading turns both arrays (`∂R_bs/∂δ_j = [w_j]×·R_bs`, see
    /// [`boresight_axes`]).
    pub(crate) boresight_axes: [DVec3; 3],
    /// The true sound speed at the arrays, m/s (interchange §3b).
    pub(crate) sound_speed_ms: f64,
}

/// The axes `w_j` with `∂R_bs/∂δ_j = [w_j]×·R_bs` for the boresight
/// `R_bs = R_z(δh)·R_y(δp)·R_x(δr)`: `R_z R_y e_x`, `R_z e_y`, `e_z` (each
/// factor's derivative is itself times its generator, moved to the left
/// through the factors before it).
pub(crate) fn boresight_axes(pitch_rad: f64, heading_rad: f64) -> [DVec3; 3] {
    let (sp, cp) = pitch_rad.sin_cos();
    let (sh, ch) = heading_rad.sin_cos();
    // R_y e_x = (cos p, 0, −sin p); R_z turns it by h.
    let roll_axis = DVec3::new(ch * cp, sh * cp, -sp);
    [roll_axis, DVec3::new(-sh, ch, 0.0), DVec3::Z]
}

/// Gathered per-lane inputs.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct BlockInputs {
    /// Interpolation weight in the attitude interval at reception.
    pub(crate) w: Lanes,
    pub(crate) sin_roll: Lanes,
    pub(crate) cos_roll: Lanes,
    pub(crate) d_roll: Lanes,
    pub(crate) sin_pitch: Lanes,
    pub(crate) cos_pitch: Lanes,
    pub(crate) d_pitch: Lanes,
    pub(crate) sin_heading: Lanes,
    pub(crate) cos_heading: Lanes,
    pub(crate) d_heading: Lanes,
    pub(crate) heave: Lanes,
    pub(crate) d_heave: Lanes,
    /// 1 / the attitude interval's duration, 1/s (the rates for the
    /// latency derivative are the steps times this).
    pub(crate) inv_dt: Lanes,
    /// Reference point at reception (north, east), m.
    pub(crate) rx_north: Lanes,
    pub(crate) rx_east: Lanes,
    /// Tx acoustic centre and axis (level frame).
    pub(crate) tx_x: Lanes,
    pub(crate) tx_y: Lanes,
    pub(crate) tx_z: Lanes,
    pub(crate) tx_ax: Lanes,
    pub(crate) tx_ay: Lanes,
    pub(crate) tx_az: Lanes,
    pub(crate) sin_tx: Lanes,
    pub(crate) sin_rx: Lanes,
    /// c · twtt, m.
    pub(crate) path_m: Lanes,
}

impl BlockInputs {
    /// Sets lane `lane`'s attitude inputs from a table row and weight.
    #[inline(always)]
    pub(crate) fn set_attitude(&mut self, lane: usize, row: &AttitudeRow, w: f64) {
        self.w[lane] = w;
        self.sin_roll[lane] = row.sin_roll;
        self.cos_roll[lane] = row.cos_roll;
        self.d_roll[lane] = row.d_roll;
        self.sin_pitch[lane] = row.sin_pitch;
        self.cos_pitch[lane] = row.cos_pitch;
        self.d_pitch[lane] = row.d_pitch;
        self.sin_heading[lane] = row.sin_heading;
        self.cos_heading[lane] = row.cos_heading;
        self.d_heading[lane] = row.d_heading;
        self.heave[lane] = row.heave;
        self.d_heave[lane] = row.d_heave;
        self.inv_dt[lane] = row.inv_dt;
    }
}

/// Per-lane results.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct BlockOutputs {
    pub(crate) x: Lanes,
    pub(crate) y: Lanes,
    pub(crate) z: Lanes,
    /// Lanes the scalar path must redo.
    pub(crate) flagged: [bool; LANES],
}

/// The parameters whose derivatives both kernels compute exactly (the
/// straight rays' [`straight_block`] and the profile's lockstep trace), in
/// the order of [`Derivatives::d_position`]: the five wobble errors.
pub(crate) const EXACT_PARAMETERS: usize = 5;

/// The §3b site errors, whose derivatives [`straight_block`] computes
/// exactly too (boresight roll, pitch, heading, surface sound speed).
pub(crate) const EXACT_SITE_PARAMETERS: usize = 4;

/// Transmit-pose vectors per lane in [`Derivatives`].
const TX_VECTORS: usize = 8;

/// Derivatives of the sounding positions with respect to the lever-arm
/// errors x and y, the yaw misalignment κ, the roll scale ρ and the latency
/// τ. The lever error is subtracted from both recorded lever arms
/// (interchange §3), so the tx centre moves by −R_tx·e and the rx centre by
/// −R_rx·e for a unit error along the vessel axis e; κ and ρ turn both
/// arrays; τ moves the time at which the recorded attitude is read, so it
/// turns and heaves both arrays at the recorded rates.
/// Structure of arrays, so that the derivative loop vectorises.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Derivatives {
    /// Input: the transmit pose's derivatives per lane, as eight vectors
    /// (columns x, y; ∂centre/∂κ, ∂centre/∂ρ; ∂axis/∂κ, ∂axis/∂ρ;
    /// ∂centre/∂τ, ∂axis/∂τ), x, y, z.
    tx: [Lanes; 3 * TX_VECTORS],
    /// Output: ∂P/∂Δx, ∂P/∂Δy, ∂P/∂κ, ∂P/∂ρ, ∂P/∂τ (x, y, z) per lane.
    d_position: [[Lanes; 3]; EXACT_PARAMETERS],
    /// Output of [`straight_block`] only: ∂P/∂δr, ∂P/∂δp, ∂P/∂δh, ∂P/∂Δc.
    d_site: [[Lanes; 3]; EXACT_SITE_PARAMETERS],
    /// Whether [`Self::d_site`] is wanted (a linearisation of the five
    /// alone skips it).
    with_site: bool,
}

impl Default for Derivatives {
    fn default() -> Self {
        Self {
            tx: [[0.0; LANES]; 3 * TX_VECTORS],
            d_position: [[[0.0; LANES]; 3]; EXACT_PARAMETERS],
            d_site: [[[0.0; LANES]; 3]; EXACT_SITE_PARAMETERS],
            with_site: false,
        }
    }
}

impl Derivatives {
    /// Derivatives that include the site errors' when `with_site`.
    pub(crate) fn new(with_site: bool) -> Self {
        Self {
            with_site,
            ..Self::default()
        }
    }

    /// Sets lane `lane`'s transmit-pose derivatives.
    #[inline(always)]
    pub(crate) fn set_tx(&mut self, lane: usize, t: &PoseDerivatives) {
        let vectors = [
            t.columns[0],
            t.columns[1],
            t.d_centre[0],
            t.d_centre[1],
            t.d_axis[0],
            t.d_axis[1],
            t.d_centre[2],
            t.d_axis[2],
        ];
        for (k, v) in vectors.iter().enumerate() {
            self.tx[3 * k][lane] = v.x;
            self.tx[3 * k + 1][lane] = v.y;
            self.tx[3 * k + 2][lane] = v.z;
        }
    }

    /// ∂P/∂(Δx, Δy, κ, ρ, τ) of every lane, to be written (for derivatives
    /// computed outside [`straight_block`]).
    #[inline(always)]
    pub(crate) fn positions_mut(&mut self) -> &mut [[Lanes; 3]; EXACT_PARAMETERS] {
        &mut self.d_position
    }

    /// ∂P/∂(parameter `which`: Δx, Δy, κ, ρ, τ, then from the straight
    /// kernel δr, δp, δh, Δc) of lane `lane`.
    #[inline(always)]
    pub(crate) fn position(&self, which: usize, lane: usize) -> DVec3 {
        let d = match which.checked_sub(EXACT_PARAMETERS) {
            None => &self.d_position[which],
            Some(site) => &self.d_site[site],
        };
        DVec3::new(d[0][lane], d[1][lane], d[2][lane])
    }
}

/// Georeferences every lane of `b` (see the module docs); with
/// `derivatives`, also the exact derivatives of each position with respect
/// to the lever-arm errors, yaw misalignment, roll scale and latency: differentiating interchange §4's three
/// equations `F(P; O_tx, O_rx) = 0` at the solution gives
/// `J·dP = (j₁·dO_tx − (P − O_tx)·da_tx, j₂·dO_rx − (P − O_rx)·da_rx,
/// ê_t·dO_tx + ê_r·dO_rx)` with `J`'s rows
/// `j₁ = a_tx − sin θt·ê_t`, `j₂ = a_rx − sin θr·ê_r`, `j₃ = ê_t + ê_r`
/// (ê the unit vectors from the centres to P), solved by Cramer's rule.
#[inline(always)]
pub(crate) fn straight_block(
    c: &BlockConstants,
    b: &BlockInputs,
    out: &mut BlockOutputs,
    derivatives: Option<&mut Derivatives>,
) {
    let mut points = [DVec3::ZERO; LANES];
    let mut step2 = [0.0; LANES];
    // The rx poses, kept for a third Newton step (the rest of each lane's
    // ends are in `b`), by component so that the lane loop stores vectors.
    let mut rx = [[0.0; LANES]; 6];
    for l in 0..LANES {
        let (p, s2, (o_rx, a_rx), flagged) = straight_lane(c, b, l);
        points[l] = p;
        step2[l] = s2;
        (rx[0][l], rx[1][l], rx[2][l]) = (o_rx.x, o_rx.y, o_rx.z);
        (rx[3][l], rx[4][l], rx[5][l]) = (a_rx.x, a_rx.y, a_rx.z);
        out.flagged[l] = flagged;
    }
    // Two steps from the first-order start suffice where the arrays are
    // close compared with the range; otherwise the whole block takes a third.
    let converged = |step2: &[f64; LANES]| {
        let mut all = true;
        for l in 0..LANES {
            let tolerance = 1e-8 * b.path_m[l];
            all &= step2[l] < tolerance * tolerance;
        }
        all
    };
    if !converged(&step2) {
        for l in 0..LANES {
            let ends = (
                DVec3::new(b.tx_x[l], b.tx_y[l], b.tx_z[l]),
                DVec3::new(b.tx_ax[l], b.tx_ay[l], b.tx_az[l]),
                b.sin_tx[l],
                DVec3::new(rx[0][l], rx[1][l], rx[2][l]),
                DVec3::new(rx[3][l], rx[4][l], rx[5][l]),
                b.sin_rx[l],
                b.path_m[l],
            );
            (points[l], step2[l]) = newton_step(points[l], ends);
        }
    }
    for l in 0..LANES {
        let tolerance = 1e-8 * b.path_m[l];
        out.flagged[l] |= !(step2[l] < tolerance * tolerance);
        out.x[l] = points[l].x;
        out.y[l] = points[l].y;
        out.z[l] = points[l].z;
    }
    if let Some(d) = derivatives {
        derivative_block(c, b, out, d);
    }
}

/// The exact derivatives of the positions in `out` (see
/// [`straight_block`]), from the same inputs: a loop of its own, so that the
/// georeferencing loop stays the one the plain evaluation runs.
#[inline(always)]
fn derivative_block(c: &BlockConstants, b: &BlockInputs, out: &BlockOutputs, d: &mut Derivatives) {
    let with_site = d.with_site;
    let (tx, result, site) = (&d.tx, &mut d.d_position, &mut d.d_site);
    for l in 0..LANES {
        let (o_rx, a_rx, _, r) = pose_lane(c, b, l);
        let o_tx = DVec3::new(b.tx_x[l], b.tx_y[l], b.tx_z[l]);
        let a_tx = DVec3::new(b.tx_ax[l], b.tx_ay[l], b.tx_az[l]);
        let (sin_tx, sin_rx) = (b.sin_tx[l], b.sin_rx[l]);
        let p = DVec3::new(out.x[l], out.y[l], out.z[l]);
        let dt = p - o_tx;
        let dr = p - o_rx;
        let et = dt * (1.0 / dt.length());
        let er = dr * (1.0 / dr.length());
        let j1 = a_tx - sin_tx * et;
        let j2 = a_rx - sin_rx * er;
        let j3 = et + er;
        let c23 = j2.cross(j3);
        let c31 = j3.cross(j1);
        let c12 = j1.cross(j2);
        let inv_det = 1.0 / j1.dot(c23);
        let t = |k: usize| DVec3::new(tx[3 * k][l], tx[3 * k + 1][l], tx[3 * k + 2][l]);
        // J·dP = (j₁·dO_tx − (P − O_tx)·da_tx, j₂·dO_rx − (P − O_rx)·da_rx,
        //         ê_t·dO_tx + ê_r·dO_rx).
        let solve = |d_otx: DVec3, d_atx: DVec3, d_orx: DVec3, d_arx: DVec3| {
            let b1 = j1.dot(d_otx) - dt.dot(d_atx);
            let b2 = j2.dot(d_orx) - dr.dot(d_arx);
            let b3 = et.dot(d_otx) + er.dot(d_orx);
            (b1 * c23 + b2 * c31 + b3 * c12) * inv_det
        };
        let results = [
            solve(-t(0), DVec3::ZERO, -r.columns[0], DVec3::ZERO),
            solve(-t(1), DVec3::ZERO, -r.columns[1], DVec3::ZERO),
            solve(t(2), t(4), r.d_centre[0], r.d_axis[0]),
            solve(t(3), t(5), r.d_centre[1], r.d_axis[1]),
            solve(t(6), t(7), r.d_centre[2], r.d_axis[2]),
        ];
        for (q, v) in results.iter().enumerate() {
            result[q][0][l] = v.x;
            result[q][1][l] = v.y;
            result[q][2][l] = v.z;
        }
        if !with_site {
            continue;
        }
        // A boresight change turns both arrays about `R·w_j` (level frame;
        // R's columns are the pose derivatives' lever columns, the third
        // their cross product): da = (R·w_j) × a, the centres stay.
        let level = |x: DVec3, y: DVec3, w: DVec3| w.x * x + w.y * y + w.z * x.cross(y);
        let (tx_x, tx_y) = (t(0), t(1));
        let mut sites = [DVec3::ZERO; EXACT_SITE_PARAMETERS];
        for (j, w) in c.boresight_axes.iter().enumerate() {
            let d_atx = level(tx_x, tx_y, *w).cross(a_tx);
            let d_arx = level(r.columns[0], r.columns[1], *w).cross(a_rx);
            sites[j] = solve(DVec3::ZERO, d_atx, DVec3::ZERO, d_arx);
        }
        // Δc: the true sines `sin θ_rec·(c_rec − Δc)/c_rec` fall by
        // `sin θ / c` and the path `c·twtt` by `path / c` per unit; with
        // `F₁ = (P − O)·a − |P − O| sin θ` and `F₃ = |P − O_tx| + |P − O_rx| − path`,
        // `J·dP = (|P − O_tx| d sin θt, |P − O_rx| d sin θr, d path)`.
        let inv_c = 1.0 / c.sound_speed_ms;
        let b1 = -dt.length() * sin_tx * inv_c;
        let b2 = -dr.length() * sin_rx * inv_c;
        let b3 = -b.path_m[l] * inv_c;
        sites[3] = (b1 * c23 + b2 * c31 + b3 * c12) * inv_det;
        for (q, v) in sites.iter().enumerate() {
            site[q][0][l] = v.x;
            site[q][1][l] = v.y;
            site[q][2][l] = v.z;
        }
    }
}

/// The pose (acoustic centre, axis) of an array at lane `l`'s time, from
/// the corrected attitude (interchange §3 inverse) and the array's lever arm
/// and axis in `c` (`lever_rx`, `rx_axis_vessel`), and whether the lane
/// must be redone on the scalar path.
#[inline(always)]
fn pose_lane(c: &BlockConstants, b: &BlockInputs, l: usize) -> (DVec3, DVec3, bool, PoseDerivatives) {
    let w = b.w[l];
    // Recorded attitude (linear in angle between samples).
    let (d_roll, d_pitch, d_heading) = (w * b.d_roll[l], w * b.d_pitch[l], w * b.d_heading[l]);
    let mut flagged = !(d_roll.abs() <= SMALL_ANGLE_RAD)
        | !(d_pitch.abs() <= SMALL_ANGLE_RAD)
        | !(d_heading.abs() <= SMALL_ANGLE_RAD);
    let (sd, cd) = sin_cos_taylor(d_roll);
    let sin_roll_rec = b.sin_roll[l] * cd + b.cos_roll[l] * sd;
    let cos_roll_rec = b.cos_roll[l] * cd - b.sin_roll[l] * sd;
    let (sd, cd) = sin_cos_taylor(d_pitch);
    let sin_pitch_rec = b.sin_pitch[l] * cd + b.cos_pitch[l] * sd;
    let cos_pitch_rec = b.cos_pitch[l] * cd - b.sin_pitch[l] * sd;
    let (sd, cd) = sin_cos_taylor(d_heading);
    let sh = b.sin_heading[l] * cd + b.cos_heading[l] * sd;
    let ch = b.cos_heading[l] * cd - b.sin_heading[l] * sd;
    let heave = b.heave[l] + w * b.d_heave[l];
    // Undo yaw misalignment (Eq 3 transposed) on the sines.
    let sin_r1 = (c.cos_yaw * sin_roll_rec - c.sin_yaw * sin_pitch_rec).clamp(-1.0, 1.0);
    let sp = (c.sin_yaw * sin_roll_rec + c.cos_yaw * sin_pitch_rec).clamp(-1.0, 1.0);
    let cp = (1.0 - sp * sp).sqrt();
    let cos_r1 = (1.0 - sin_r1 * sin_r1).sqrt();
    // Undo roll scale: r = r1 + (1/ρ − 1)·r1 (exact when ρ = 1: the step is 0).
    flagged |= !(sin_r1.abs() <= ASIN_POLY_MAX);
    let r1 = asin_poly(sin_r1);
    let roll_step = c.inv_roll_scale_minus_one * r1;
    flagged |= !(roll_step.abs() <= SMALL_ANGLE_RAD);
    let (sd, cd) = sin_cos_taylor(roll_step);
    let sr = sin_r1 * cd + cos_r1 * sd;
    let cr = cos_r1 * cd - sin_r1 * sd;
    // R_level_from_vessel = R_z(h)·R_y(p)·R_x(r), by columns.
    let m0 = DVec3::new(ch * cp, sh * cp, -sp);
    let m1 = DVec3::new(ch * sp * sr - sh * cr, sh * sp * sr + ch * cr, cp * sr);
    let m2 = DVec3::new(ch * sp * cr + sh * sr, sh * sp * cr - ch * sr, cp * cr);
    let rotate = |v: DVec3| m0 * v.x + m1 * v.y + m2 * v.z;
    // The array's pose (interchange §4).
    let centre = DVec3::new(b.rx_north[l], b.rx_east[l], c.ref_below_waterline_m - heave) + rotate(c.lever_rx);
    let axis = rotate(c.rx_axis_vessel);
    // Derivatives of the pose. Rotating by dθ about a level-frame axis n
    // moves any R·v by dθ·n × R·v: roll turns about R·e_x (= m0), pitch
    // about R_z(h)·e_y. Yaw misalignment κ moves the corrected angles by
    // dr/dκ = −sin p/(ρ cos r₁), dp/dκ = sin r₁/cos p (differentiating the
    // Eq 3 inverse above); roll scale by dr/dρ = −r₁/ρ² (r = r₁/ρ). Latency
    // τ reads the recorded attitude at t + τ, so the recorded angles and
    // heave move at their interval's rates (step · 1/Δt); through the same
    // inverse, d sin r₁ = cos κ cos r_rec ṙ_rec − sin κ cos p_rec ṗ_rec and
    // d sin p = sin κ cos r_rec ṙ_rec + cos κ cos p_rec ṗ_rec give
    // dr/dτ = (d sin r₁ / cos r₁)/ρ and dp/dτ = d sin p / cos p; heading
    // turns about the level z axis at ḣ_rec, and the centre heaves
    // (z = ref − heave). Navigation is read at t: τ does not move it.
    let lever_level = rotate(c.lever_rx);
    let pitch_axis = DVec3::new(-sh, ch, 0.0);
    let inv_cos_r1 = 1.0 / cos_r1;
    let dr_dk = -sp * inv_cos_r1 * c.inv_roll_scale;
    let dp_dk = sin_r1 / cp;
    let dr_drho = -r1 * c.inv_roll_scale * c.inv_roll_scale;
    let (roll_rate, pitch_rate) = (b.d_roll[l] * b.inv_dt[l], b.d_pitch[l] * b.inv_dt[l]);
    let (heading_rate, heave_rate) = (b.d_heading[l] * b.inv_dt[l], b.d_heave[l] * b.inv_dt[l]);
    let (roll_term, pitch_term) = (cos_roll_rec * roll_rate, cos_pitch_rec * pitch_rate);
    let dr_dtau = (c.cos_yaw * roll_term - c.sin_yaw * pitch_term) * inv_cos_r1 * c.inv_roll_scale;
    let dp_dtau = (c.sin_yaw * roll_term + c.cos_yaw * pitch_term) / cp;
    let turn = |v: DVec3, dr: f64, dp: f64| dr * m0.cross(v) + dp * pitch_axis.cross(v);
    let turn_in_time = |v: DVec3| turn(v, dr_dtau, dp_dtau) + heading_rate * DVec3::Z.cross(v);
    let derivatives = PoseDerivatives {
        columns: [m0, m1],
        d_centre: [
            turn(lever_level, dr_dk, dp_dk),
            turn(lever_level, dr_drho, 0.0),
            turn_in_time(lever_level) - DVec3::new(0.0, 0.0, heave_rate),
        ],
        d_axis: [turn(axis, dr_dk, dp_dk), turn(axis, dr_drho, 0.0), turn_in_time(axis)],
    };
    (centre, axis, flagged, derivatives)
}

/// How an array's pose changes with the parameters that turn it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PoseDerivatives {
    /// R·e_x and R·e_y: the centre moves by −these per unit lever-arm error x, y.
    pub(crate) columns: [DVec3; 2],
    /// ∂centre/∂κ, ∂centre/∂ρ and ∂centre/∂τ.
    pub(crate) d_centre: [DVec3; 3],
    /// ∂axis/∂κ, ∂axis/∂ρ and ∂axis/∂τ.
    pub(crate) d_axis: [DVec3; 3],
}

impl PoseDerivatives {
    /// All zero.
    pub(crate) const ZERO: Self = Self {
        columns: [DVec3::ZERO; 2],
        d_centre: [DVec3::ZERO; 3],
        d_axis: [DVec3::ZERO; 3],
    };
}

/// Poses of [`LANES`] arrays at once (for the transmit events): the
/// attitude inputs and the reference point (`rx_north`, `rx_east`) of `b`,
/// the lever arm and axis of `c`. Outputs centre in `x`, `y`, `z`, the axis
/// in `axis`.
#[inline(always)]
pub(crate) fn pose_block(
    c: &BlockConstants,
    b: &BlockInputs,
    out: &mut BlockOutputs,
    axis: &mut [DVec3; LANES],
    derivatives: Option<&mut [PoseDerivatives; LANES]>,
) {
    match derivatives {
        Some(derivatives) => {
            for l in 0..LANES {
                let (centre, a, flagged, d) = pose_lane(c, b, l);
                out.x[l] = centre.x;
                out.y[l] = centre.y;
                out.z[l] = centre.z;
                axis[l] = a;
                derivatives[l] = d;
                out.flagged[l] = flagged;
            }
        }
        None => {
            for l in 0..LANES {
                let (centre, a, flagged, _) = pose_lane(c, b, l);
                out.x[l] = centre.x;
                out.y[l] = centre.y;
                out.z[l] = centre.z;
                axis[l] = a;
                out.flagged[l] = flagged;
            }
        }
    }
}

#[inline(always)]
fn straight_lane(c: &BlockConstants, b: &BlockInputs, l: usize) -> (DVec3, f64, (DVec3, DVec3), bool) {
    // Rx pose at reception.
    let (o_rx, a_rx, mut flagged, _) = pose_lane(c, b, l);
    let o_tx = DVec3::new(b.tx_x[l], b.tx_y[l], b.tx_z[l]);
    let a_tx = DVec3::new(b.tx_ax[l], b.tx_ay[l], b.tx_az[l]);
    let (sin_tx, sin_rx, path_m) = (b.sin_tx[l], b.sin_rx[l], b.path_m[l]);
    flagged |= !(path_m * path_m > (o_tx - o_rx).length_squared());
    // Single-apex start (see `wobble_beam::single_apex_direction`).
    let g = a_tx.dot(a_rx);
    let one_minus_g2 = 1.0 - g * g;
    flagged |= !(one_minus_g2 > 1e-12);
    let inv = 1.0 / one_minus_g2;
    let alpha = (sin_tx - g * sin_rx) * inv;
    let beta = (sin_rx - g * sin_tx) * inv;
    let gamma2 = (1.0 - (alpha * alpha + beta * beta + 2.0 * alpha * beta * g)) * inv;
    flagged |= !(gamma2 >= 0.0);
    let gamma = gamma2.max(0.0).sqrt();
    let base = alpha * a_tx + beta * a_rx;
    let normal = a_tx.cross(a_rx);
    let u1 = base + gamma * normal;
    let u2 = base - gamma * normal;
    let u = if u1.z >= u2.z { u1 } else { u2 };
    flagged |= !(u.z > 0.0);
    // First-order bistatic start: the single-apex ray from O = M + δ, where
    // δ ⊥ u moves the apex onto both cones' axes planes to first order:
    // (O − O_tx)·t̂ = 0 and (O − O_rx)·r̂ = 0 with t̂, r̂ the array axes'
    // components across u. Then O + (c·twtt/2)·u satisfies interchange §4's
    // three equations to O(|O_tx − O_rx|²/range).
    let t_hat = a_tx - sin_tx * u;
    let r_hat = a_rx - sin_rx * u;
    let d = o_tx - o_rx;
    let ru = r_hat.cross(u);
    let ut = u.cross(t_hat);
    let det = t_hat.dot(ru);
    let delta = (0.5 * d.dot(t_hat) * ru - 0.5 * d.dot(r_hat) * ut) * (1.0 / det);
    let delta = if det.abs() > 1e-9 { delta } else { DVec3::ZERO };
    let p = 0.5 * (o_tx + o_rx) + delta + 0.5 * path_m * u;
    // Exact bistatic Newton solve (interchange §4), rows scaled by the
    // ranges. (Calls written out: an inner loop would keep the lane loop
    // from being vectorised.)
    let ends = (o_tx, a_tx, sin_tx, o_rx, a_rx, sin_rx, path_m);
    let (p, _) = newton_step(p, ends);
    let (p, step2) = newton_step(p, ends);
    (p, step2, (o_rx, a_rx), flagged)
}

/// The two array ends and the path length of one sounding.
type Ends = (DVec3, DVec3, f64, DVec3, DVec3, f64, f64);

/// One Newton step of interchange §4's three equations, rows scaled by
/// |P − O_tx|, |P − O_rx| and their product; returns the new point and |step|².
#[inline(always)]
fn newton_step(p: DVec3, (o_tx, a_tx, sin_tx, o_rx, a_rx, sin_rx, path_m): Ends) -> (DVec3, f64) {
    let dt = p - o_tx;
    let dr = p - o_rx;
    let lt = dt.length();
    let lr = dr.length();
    let f1 = lt * (dt.dot(a_tx) - lt * sin_tx);
    let f2 = lr * (dr.dot(a_rx) - lr * sin_rx);
    let f3 = lt * lr * (lt + lr - path_m);
    let j1 = lt * a_tx - sin_tx * dt;
    let j2 = lr * a_rx - sin_rx * dr;
    let j3 = lr * dt + lt * dr;
    let c23 = j2.cross(j3);
    let det = j1.dot(c23);
    let step = (f1 * c23 + f2 * j3.cross(j1) + f3 * j1.cross(j2)) * (1.0 / det);
    (p - step, step.length_squared())
}
