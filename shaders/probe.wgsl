// Placeholder until the GPU twin of `probe` lands.
@compute @workgroup_size(64)
fn main() {}
