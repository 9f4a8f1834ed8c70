// Placeholder until the GPU twin of `reorder` lands.
@compute @workgroup_size(64)
fn main() {}
