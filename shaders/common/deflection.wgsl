// The update's side of the no-penetration correction, the twin of `deflected` in
// `systems/src/deflect/cpu.rs`: on each axis with a correction, v = v_from + delta and
// r = r_from + v dt; the other axes keep the update's r and v.

struct Motion {
    r: vec3<f32>,
    v: vec3<f32>,
}

fn deflected(delta: vec3<f32>, r_from: vec3<f32>, v_from: vec3<f32>, step_dt: f32, m: Motion) -> Motion {
    let on = delta != vec3<f32>(0.0);
    let v_new = v_from + delta;
    return Motion(select(m.r, r_from + v_new * step_dt, on), select(m.v, v_new, on));
}
