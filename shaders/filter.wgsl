// Placeholder until the GPU twin of `filter` lands.
@compute @workgroup_size(64)
fn main() {}
