// Placeholder until the GPU twin of `tabulate` lands.
@compute @workgroup_size(64)
fn main() {}
