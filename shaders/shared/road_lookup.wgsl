// Catmull–Rom reading of the batch's unit road grids: the twin of `src/road/grid.rs`
// (`scaled_corner_inputs`). The grid holds each distinct road once at C = 1 m³ without the
// ramp-in; an instance reads √C·w(l)·CR(l), w the raised-cosine ramp-in over its ramp length.
// Needs, from the including stage: `road_grid: array<f32>` (binding), `globals.grid_stride`,
// `globals.dx`.

const ROAD_PI: f32 = 3.141592653589793;

fn catmull_rom(p0: f32, p1: f32, p2: f32, p3: f32, t: f32) -> f32 {
    let a = -p0 + 3.0 * p1 - 3.0 * p2 + p3;
    let b = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3;
    let c = -p0 + p2;
    return 0.5 * (((a * t + b) * t + c) * t + 2.0 * p1);
}

fn catmull_rom_slope(p0: f32, p1: f32, p2: f32, p3: f32, t: f32) -> f32 {
    let a = -p0 + 3.0 * p1 - 3.0 * p2 + p3;
    let b = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3;
    let c = -p0 + p2;
    return 0.5 * ((3.0 * a * t + 2.0 * b) * t + c);
}

// Sample j of a track row starting at `base`; 0 before the start, the last value past the
// end (as the CPU grid does).
fn grid_sample(base: u32, len: u32, j: i32) -> f32 {
    if (j < 0) {
        return 0.0;
    }
    return road_grid[base + min(u32(j), len - 1u)];
}

// Height (m) and slope per sample (m) at fixed-point position pos of the row at `base`, as
// instance `inst` sees it: √C times the ramp window w(l), l = pos·dx, times the unit road,
// and the slope of that product (w' per sample = dw/dl · dx).
fn road_height_slope(inst: Instance, base: u32, len: u32, pos: vec2<u32>) -> vec2<f32> {
    let j = i32(pos.x);
    // The top 24 bits of the fraction: exact in f32.
    let t = f32(pos.y >> 8u) * (1.0 / 16777216.0);
    let p0 = grid_sample(base, len, j - 1);
    let p1 = grid_sample(base, len, j);
    let p2 = grid_sample(base, len, j + 1);
    let p3 = grid_sample(base, len, j + 2);
    let h = catmull_rom(p0, p1, p2, p3, t);
    let s = catmull_rom_slope(p0, p1, p2, p3, t);
    let l = (f32(pos.x) + t) * globals.dx;
    if (l >= inst.ramp_len) {
        return inst.sqrt_c * vec2<f32>(h, s);
    }
    let a = ROAD_PI * l / inst.ramp_len;
    let w = 0.5 * (1.0 - cos(a));
    let dw = 0.5 * ROAD_PI / inst.ramp_len * sin(a) * globals.dx;
    return inst.sqrt_c * vec2<f32>(w * h, w * s + dw * h);
}

// Road heights (m) and vertical velocities (m/s) under the four corners at half-step m:
// front wheels at V·t, rear wheels a wheelbase behind, flat where the distance is ≤ 0;
// corner tracks [0, 1, 0, 1] (CORNER_TRACK).
struct CornerRoad {
    z: vec4<f32>,
    zd: vec4<f32>,
}

fn corner_inputs(inst: Instance, row0: u32, half_step: u32) -> CornerRoad {
    let front = fixed_mul(half_step, inst.pos_int, inst.pos_frac);
    let rear = fixed_sub(front, vec2<u32>(globals.wheelbase_int, globals.wheelbase_frac));
    let front_valid = front.x != 0u || front.y != 0u;
    let len = inst.grid_len;
    let base_l = row0;
    let base_r = row0 + globals.grid_stride;
    var z = vec4<f32>(0.0);
    var s = vec4<f32>(0.0);
    if (front_valid) {
        let l = road_height_slope(inst, base_l, len, front);
        let r = road_height_slope(inst, base_r, len, front);
        z.x = l.x;
        s.x = l.y;
        z.y = r.x;
        s.y = r.y;
    }
    if (rear.valid) {
        let l = road_height_slope(inst, base_l, len, rear.value);
        let r = road_height_slope(inst, base_r, len, rear.value);
        z.z = l.x;
        s.z = l.y;
        z.w = r.x;
        s.w = r.y;
    }
    return CornerRoad(z, s * inst.speed_over_dx);
}
