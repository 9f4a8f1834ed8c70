// Placeholder until the GPU twin of `sort` lands.
@compute @workgroup_size(64)
fn main() {}
