//! Frame-tagged rotations and vectors, and the elementary rotations of Eq 6.

use glam::{DMat3, DVec3};
use std::marker::PhantomData;
use std::ops::Mul;

/// Marker: the vessel frame (x bow, y starboard, z down).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Vessel;
/// Marker: the local level frame (x north, y east, z down; NED).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Level;
/// Marker: a transducer array's own frame (x along the tx array axis for the
/// transmitter, y along the rx array axis for the receiver).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Array;

/// A vector expressed in frame `F`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameVec<F> {
    /// Components in frame `F` (metres, or unitless for directions).
    pub v: DVec3,
    _frame: PhantomData<F>,
}

impl<F> FrameVec<F> {
    /// A vector with components (x, y, z) in frame `F`.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self::from_dvec(DVec3::new(x, y, z))
    }
    /// Tags an untyped vector with frame `F`.
    pub const fn from_dvec(v: DVec3) -> Self {
        Self { v, _frame: PhantomData }
    }
}

impl<F> std::ops::Add for FrameVec<F> {
    type Output = FrameVec<F>;
    fn add(self, rhs: Self) -> Self {
        Self::from_dvec(self.v + rhs.v)
    }
}

impl<F> std::ops::Sub for FrameVec<F> {
    type Output = FrameVec<F>;
    fn sub(self, rhs: Self) -> Self {
        Self::from_dvec(self.v - rhs.v)
    }
}

/// A rotation that maps vectors of frame `From` into frame `To`
/// (read the type as "To from From": `Rotation<Level, Vessel>` is
/// `r_level_from_vessel`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation<To, From> {
    /// The orthonormal matrix (columns are `From`'s axes in `To`).
    pub m: DMat3,
    _frames: PhantomData<(To, From)>,
}

impl<To, From> Rotation<To, From> {
    /// Wraps a matrix. The caller asserts it is a proper rotation.
    pub const fn from_matrix(m: DMat3) -> Self {
        Self {
            m,
            _frames: PhantomData,
        }
    }
    /// The inverse rotation (the transpose).
    pub fn inverse(&self) -> Rotation<From, To> {
        Rotation::from_matrix(self.m.transpose())
    }
    /// Applies the rotation to an untyped vector.
    pub fn apply(&self, v: DVec3) -> DVec3 {
        self.m * v
    }
}

/// `Rotation<A, B> * Rotation<B, C> = Rotation<A, C>`: only frames that meet
/// compose.
impl<A, B, C> Mul<Rotation<B, C>> for Rotation<A, B> {
    type Output = Rotation<A, C>;
    fn mul(self, rhs: Rotation<B, C>) -> Rotation<A, C> {
        Rotation::from_matrix(self.m * rhs.m)
    }
}

/// `Rotation<A, B> * FrameVec<B> = FrameVec<A>`.
impl<A, B> Mul<FrameVec<B>> for Rotation<A, B> {
    type Output = FrameVec<A>;
    fn mul(self, rhs: FrameVec<B>) -> FrameVec<A> {
        FrameVec::from_dvec(self.m * rhs.v)
    }
}

/// R(r) of Eq 6: rotation about x by `angle_rad` (right-handed; with x bow
/// and z down, positive roll puts starboard down).
pub fn rot_x(angle_rad: f64) -> DMat3 {
    let (s, c) = angle_rad.sin_cos();
    DMat3::from_cols(DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, c, s), DVec3::new(0.0, -s, c))
}

/// R(p) of Eq 6: rotation about y by `angle_rad` (positive pitch raises
/// the bow).
pub fn rot_y(angle_rad: f64) -> DMat3 {
    let (s, c) = angle_rad.sin_cos();
    DMat3::from_cols(DVec3::new(c, 0.0, -s), DVec3::new(0.0, 1.0, 0.0), DVec3::new(s, 0.0, c))
}

/// R(κ) of Eq 6: rotation about z by `angle_rad` (positive clockwise from
/// north seen from above, z being down).
pub fn rot_z(angle_rad: f64) -> DMat3 {
    let (s, c) = angle_rad.sin_cos();
    DMat3::from_cols(DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0), DVec3::new(0.0, 0.0, 1.0))
}
