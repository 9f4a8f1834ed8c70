// Placeholder until the GPU twin of `confine` lands.
@compute @workgroup_size(64)
fn main() {}
