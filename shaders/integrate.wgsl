// Placeholder until the GPU twin of `integrate` lands.
@compute @workgroup_size(64)
fn main() {}
