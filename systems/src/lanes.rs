//! Vectors of f32 for the pair loops, over pulp's `Simd` (which picks the instruction
//! set at run time and compiles the loop for it), with the three things pulp leaves
//! out and the loops need: a comparison's lanes as bits, the hits of a comparison
//! packed into a list, and a gather.

use std::ops::{Add, Div, Mul, Sub};

use glam::Vec3;
use pulp::Simd;
use sluice_engine::Lanes;
use sluice_engine::real::Real;

/// One f32 per lane, with the token of the instruction set that made it.
#[derive(Clone, Copy)]
pub struct V<S: Simd> {
    pub s: S,
    pub v: S::f32s,
}

macro_rules! binop {
    ($trait:ident, $method:ident, $op:ident) => {
        impl<S: Simd> $trait for V<S> {
            type Output = V<S>;

            #[inline(always)]
            fn $method(self, o: V<S>) -> V<S> {
                V {
                    s: self.s,
                    v: self.s.$op(self.v, o.v),
                }
            }
        }
    };
}

binop!(Add, add, add_f32s);
binop!(Sub, sub, sub_f32s);
binop!(Mul, mul, mul_f32s);
binop!(Div, div, div_f32s);

impl<S: Simd> V<S> {
    #[inline(always)]
    pub fn new(s: S, x: f32) -> V<S> {
        V {
            s,
            v: s.splat_f32s(x),
        }
    }

    #[inline(always)]
    pub fn max(self, o: V<S>) -> V<S> {
        V {
            s: self.s,
            v: self.s.max_f32s(self.v, o.v),
        }
    }

    #[inline(always)]
    pub fn abs(self) -> V<S> {
        V {
            s: self.s,
            v: self.s.abs_f32s(self.v),
        }
    }

    /// `self` where `m`, else 0.
    #[inline(always)]
    pub fn or_zero(self, m: S::m32s) -> V<S> {
        let zero = self.s.splat_f32s(0.0);
        V {
            s: self.s,
            v: self.s.select_f32s(m, self.v, zero),
        }
    }

    #[inline(always)]
    pub fn sum(self) -> f32 {
        self.s.reduce_sum_f32s(self.v)
    }

    #[inline(always)]
    pub fn max_lane(self) -> f32 {
        self.s.reduce_max_f32s(self.v)
    }
}

impl<S: Wide> Real for V<S> {
    #[inline(always)]
    fn splat(self, x: f32) -> V<S> {
        V::new(self.s, x)
    }

    #[inline(always)]
    fn sqrt(self) -> V<S> {
        V {
            s: self.s,
            v: self.s.sqrt_f32s(self.v),
        }
    }

    #[inline(always)]
    fn negative_or_zero(self, then: V<S>) -> V<S> {
        let m = self.s.less_than_f32s(self.v, self.s.splat_f32s(0.0));
        then.or_zero(m)
    }

    /// Newton's method on y^7 = u from the tangent at u = 1, y = (u + 6) / 7: three
    /// steps reach f32's precision for u in [0.5, 2] (the error squares each step, from
    /// 0.04 at the ends), and one would do for the |u - 1| < 1e-2 of a pair's hydrostatic
    /// ratio. No instruction set has a power, and `f32::powf` lane by lane, a call per
    /// lane with every vector register saved around it, made the hydrostatic diffusion
    /// loop 3.6 times slower than the scalar one (0.69 against 2.48 steps/s on
    /// `spheric_test2_modern` at dp 0.02). It differs from `powf` by about an ulp. The
    /// diffusion takes it only where a pair's ratio is beyond `root_series`' reach.
    #[inline(always)]
    fn root_gamma(self) -> V<S> {
        debug_assert_eq!(sluice_engine::params::GAMMA, 7.0);
        let (six, seventh) = (self.splat(6.0), self.splat(1.0 / 7.0));
        let mut y = (self + six) * seventh;
        for _ in 0..3 {
            let y2 = y * y;
            let y6 = y2 * y2 * y2;
            y = (six * y + self / y6) * seventh;
        }
        y
    }

    #[inline(always)]
    fn within(self, bound: f32) -> bool {
        let s = self.s;
        let inside = s.less_than_or_equal_f32s(self.abs().v, s.splat_f32s(bound));
        s.bits(inside) == (1u32 << S::F32_LANES) - 1
    }
}

/// The first vector of `x` (at least a whole vector long).
#[inline(always)]
pub fn load_f32s<S: Simd>(x: &[f32]) -> S::f32s {
    bytemuck::pod_read_unaligned(bytemuck::cast_slice(&x[..S::F32_LANES]))
}

/// The first vector of `x` (at least a whole vector long).
#[inline(always)]
pub fn load_u32s<S: Simd>(x: &[u32]) -> S::u32s {
    bytemuck::pod_read_unaligned(bytemuck::cast_slice(&x[..S::U32_LANES]))
}

/// The three components of the `Vec3`s at `index3` (three times their indices) of `v`.
///
/// # Safety
/// Every lane of `index3` is 3 b for some b < `v.len()`.
#[inline(always)]
pub unsafe fn gather3<S: Wide>(s: S, v: &[Vec3], index3: S::u32s) -> [V<S>; 3] {
    let flat: &[f32] = bytemuck::cast_slice(v);
    // SAFETY: 3 b + 2 < 3 len, and the slices start at most 2 floats in.
    let at = |k: usize| V {
        s,
        v: unsafe { s.gather(&flat[k..], index3) },
    };
    [at(0), at(1), at(2)]
}

/// A loop written twice: the scalar reference and a vector twin generic over the
/// instruction set. [`by_width`] runs the one a run's lane width names, so that
/// choice, and what is compiled where, is written once for every pair loop.
pub trait Widths: Sized {
    type Output;
    fn scalar(self) -> Self::Output;
    fn wide<S: Wide>(self, s: S) -> Self::Output;
}

/// Runs `work` at the width `lanes` names: a width the CPU lacks was refused when the
/// run started (`Lanes::checked`).
pub fn by_width<W: Widths>(lanes: Lanes, work: W) -> W::Output {
    const CHECKED: &str = "Lanes::checked admits only the widths this CPU has";
    match lanes {
        Lanes::Scalar => work.scalar(),
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx2 => work.wide(pulp::x86::V3::try_new().expect(CHECKED)),
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx512 => work.wide(pulp::x86::V4::try_new().expect(CHECKED)),
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("{CHECKED}: scalar only off x86-64"),
    }
}

/// What the pair loops need beyond pulp's `Simd`.
///
/// # Safety
/// `gather` reads `data[index]` for every lane without a bounds check: an implementor
/// must read exactly those, and a caller must pass indices inside `data`.
pub unsafe trait Wide: Simd {
    /// The lanes of `m` as the bits of a word, lane 0 the lowest.
    fn bits(self, m: Self::m32s) -> u32;

    /// Writes the lanes of `index` whose bits are set in `bits`, in order, at
    /// `out[0..]`, and returns how many; `out` must hold a whole vector (its lanes past
    /// the count are left undefined).
    fn compress(self, bits: u32, index: Self::u32s, out: &mut [u32]) -> usize;

    /// `data[index]` for every lane.
    ///
    /// # Safety
    /// Every lane of `index` is below `data.len()`.
    unsafe fn gather(self, data: &[f32], index: Self::u32s) -> Self::f32s;

    /// 0, 1, 2, ... in the lanes.
    fn iota(self) -> Self::u32s;

    /// Runs `task` inside the instruction set's target features (pulp's `vectorize`),
    /// where the vector code inlined into it is compiled for them.
    #[inline(always)]
    fn run<T: Task<Self>>(self, task: T) -> T::Output {
        self.vectorize_task(Enter { s: self, task })
    }

    /// pulp's `vectorize` of the instruction set.
    fn vectorize_task<F: pulp::NullaryFnOnce>(self, f: F) -> F::Output;
}

/// Work a vector loop runs inside its instruction set's target features: an
/// implementor marks `call` `#[inline(always)]`, and so is every function it calls, so
/// that all of it is compiled with the features. (A closure is not: LLVM is free to
/// leave a large one out of line, and it then runs every vector operation as a call.
/// The interaction with density diffusion was one, at a tenth of the speed.)
pub trait Task<S: Wide> {
    type Output;
    fn call(self, s: S) -> Self::Output;
}

struct Enter<S, T> {
    s: S,
    task: T,
}

impl<S: Wide, T: Task<S>> pulp::NullaryFnOnce for Enter<S, T> {
    type Output = T::Output;

    #[inline(always)]
    fn call(self) -> T::Output {
        self.task.call(self.s)
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::{__m256, __m256i, __m512, __m512i};
    use std::mem::transmute;

    use pulp::x86::{V3, V4};
    use pulp::{b16, m32x8, u32x8, u32x16};

    use super::Wide;

    /// For each 8-bit mask, the lanes a permute takes to pack the set ones first.
    static PACK8: [[u32; 8]; 256] = {
        let mut t = [[0u32; 8]; 256];
        let mut m = 0;
        while m < 256 {
            let (mut k, mut n) = (0, 0);
            while k < 8 {
                if m & (1 << k) != 0 {
                    t[m][n] = k as u32;
                    n += 1;
                }
                k += 1;
            }
            m += 1;
        }
        t
    };

    // SAFETY: the hardware gathers read exactly `data[index]` of each lane.
    unsafe impl Wide for V3 {
        #[inline(always)]
        fn bits(self, m: m32x8) -> u32 {
            // SAFETY: same size; a pulp mask is the lanes' bits.
            let m: __m256 = unsafe { transmute(m) };
            self.avx._mm256_movemask_ps(m) as u32
        }

        #[inline(always)]
        fn compress(self, bits: u32, index: u32x8, out: &mut [u32]) -> usize {
            let out = &mut out[..8];
            // SAFETY: same size.
            let idx: __m256i = unsafe { transmute(index) };
            // SAFETY: PACK8 rows are 8 u32s.
            let perm = unsafe {
                self.avx
                    ._mm256_loadu_si256(PACK8[bits as usize].as_ptr().cast())
            };
            let packed = self.avx2._mm256_permutevar8x32_epi32(idx, perm);
            // SAFETY: `out` holds 8 u32s.
            unsafe {
                self.avx
                    ._mm256_storeu_si256(out.as_mut_ptr().cast(), packed)
            };
            bits.count_ones() as usize
        }

        #[inline(always)]
        unsafe fn gather(self, data: &[f32], index: u32x8) -> pulp::f32x8 {
            // SAFETY: the caller keeps every index inside `data`.
            unsafe {
                let index: __m256i = transmute(index);
                transmute(self.avx2._mm256_i32gather_ps::<4>(data.as_ptr(), index))
            }
        }

        #[inline(always)]
        fn iota(self) -> u32x8 {
            u32x8(0, 1, 2, 3, 4, 5, 6, 7)
        }

        #[inline(always)]
        fn vectorize_task<F: pulp::NullaryFnOnce>(self, f: F) -> F::Output {
            self.vectorize(f)
        }
    }

    // SAFETY: the hardware gathers read exactly `data[index]` of each lane.
    unsafe impl Wide for V4 {
        #[inline(always)]
        fn bits(self, m: b16) -> u32 {
            m.0 as u32
        }

        #[inline(always)]
        fn compress(self, bits: u32, index: u32x16, out: &mut [u32]) -> usize {
            let out = &mut out[..16];
            // SAFETY: same size.
            let idx: __m512i = unsafe { transmute(index) };
            // A compress in registers, then a plain store: a compressing store to
            // memory is microcoded on some cores.
            let packed = self.avx512f._mm512_maskz_compress_epi32(bits as u16, idx);
            // SAFETY: `out` holds 16 u32s.
            unsafe {
                self.avx512f
                    ._mm512_storeu_si512(out.as_mut_ptr().cast(), packed)
            };
            bits.count_ones() as usize
        }

        #[inline(always)]
        unsafe fn gather(self, data: &[f32], index: u32x16) -> pulp::f32x16 {
            // SAFETY: the caller keeps every index inside `data`.
            unsafe {
                let index: __m512i = transmute(index);
                let v: __m512 = self.avx512f._mm512_i32gather_ps::<4>(index, data.as_ptr());
                transmute(v)
            }
        }

        #[inline(always)]
        fn iota(self) -> u32x16 {
            u32x16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
        }

        #[inline(always)]
        fn vectorize_task<F: pulp::NullaryFnOnce>(self, f: F) -> F::Output {
            self.vectorize(f)
        }
    }
}
