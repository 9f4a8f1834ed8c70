//! The byte layout a GPU twin's `#[repr(C)]` uniform struct has on the host, declared
//! beside the struct (`LAYOUTS`) so that a naga test can hold its WGSL twin to it: a
//! member moved, retyped or left out on one side shifts an offset or the size, and the
//! shader then reads the wrong word without any error at run time.

/// A host struct as its WGSL twin must lay it out.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// The struct's name in the shader.
    pub wgsl: &'static str,
    /// Its members that carry a value, by name and byte offset; padding (a name that
    /// starts with `_`) is named freely on each side and only counts in the size.
    pub members: &'static [(&'static str, usize)],
    pub size: usize,
}

/// `layout!("Band", Band { axis, low, high, below, above })`: the `Layout` of a host
/// struct, from its members that carry a value (the padding is in the size).
#[macro_export]
macro_rules! layout {
    ($wgsl:literal, $ty:ty { $($member:ident),* $(,)? }) => {
        $crate::gpu::Layout {
            wgsl: $wgsl,
            members: &[$((stringify!($member), ::core::mem::offset_of!($ty, $member))),*],
            size: ::core::mem::size_of::<$ty>(),
        }
    };
}
