// Placeholder until the GPU twin of `reduce` lands.
@compute @workgroup_size(64)
fn main() {}
