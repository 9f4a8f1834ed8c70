// Placeholder until the GPU twin of `exclude` lands.
@compute @workgroup_size(64)
fn main() {}
