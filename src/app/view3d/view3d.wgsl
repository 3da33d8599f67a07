// Shaders of the 3D view. Only uniform and vertex/instance buffers (no storage buffers), so
// they run on WebGL2 as well as on WebGPU, Vulkan and GL.
//
// Colours arrive in linear RGB; `encode` converts them for the target (egui blends in gamma
// space on a non-sRGB target) and every fragment is written premultiplied, like egui's own.

struct Uniforms {
    clip_from_world: mat4x4<f32>,
    // Unit direction towards the light (world), w unused.
    light_dir: vec4<f32>,
    // x, y: viewport size [px]; z: 1 when the target needs sRGB encoding in the shader; w unused.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

fn encode(c: vec3<f32>) -> vec3<f32> {
    if u.viewport.z > 0.5 {
        return linear_to_srgb(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)));
    }
    return c;
}

fn shade(base: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    // Key light plus a sky/ground ambient, so faces turned away still show their colour.
    let key = max(dot(n, u.light_dir.xyz), 0.0);
    let ambient = mix(0.28, 0.5, 0.5 + 0.5 * n.z);
    return base * (ambient + 0.65 * key);
}

// ---------------------------------------------------------------------------------------------
// Instanced unit meshes (leaders, followers).

struct MeshIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tint: f32,
    @location(3) rot_x: vec3<f32>,
    @location(4) rot_y: vec3<f32>,
    @location(5) rot_z: vec3<f32>,
    @location(6) scale: vec3<f32>,
    @location(7) translation: vec3<f32>,
    @location(8) color: vec4<f32>,
};

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec3<f32>,
};

@vertex
fn vs_mesh(v: MeshIn) -> MeshOut {
    let rot = mat3x3<f32>(v.rot_x, v.rot_y, v.rot_z);
    let world = rot * (v.position * v.scale) + v.translation;
    var out: MeshOut;
    out.clip = u.clip_from_world * vec4<f32>(world, 1.0);
    // Inverse-transpose of rot * diag(scale) is rot * diag(1 / scale).
    out.normal = rot * (v.normal / v.scale);
    var c = v.color.rgb;
    if v.tint > 0.0 {
        c = mix(c, vec3<f32>(1.0), v.tint);
    } else {
        c = c * (1.0 + v.tint);
    }
    out.color = c;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    return vec4<f32>(encode(shade(in.color, n)), 1.0);
}

// ---------------------------------------------------------------------------------------------
// Lines as camera-facing quads: one instance per segment, six vertices per instance, expanded
// in screen space so the width is in pixels and the same on every backend.

struct LineIn {
    @builtin(vertex_index) vertex: u32,
    // xyz: start [m]; w: width [px].
    @location(0) a: vec4<f32>,
    // xyz: end [m]; w unused.
    @location(1) b: vec4<f32>,
    @location(2) color_a: vec4<f32>,
    @location(3) color_b: vec4<f32>,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    // Signed distance from the centre line [px] and the line's half width [px].
    @location(1) across: f32,
    @location(2) half_width: f32,
};

// Expand corner `vertex` (0..6) of the segment a–b into a quad `width_px` wide on screen.
fn expand_line(vertex: u32, a: vec3<f32>, b: vec3<f32>, color_a: vec4<f32>, color_b: vec4<f32>, width_px: f32) -> LineOut {
    var out: LineOut;
    // Two triangles: (0,-) (1,-) (0,+) / (0,+) (1,-) (1,+).
    let i = vertex % 6u;
    let at_b = i == 1u || i == 4u || i == 5u;
    let side = select(-1.0, 1.0, i == 2u || i == 3u || i == 5u);

    var ca = u.clip_from_world * vec4<f32>(a, 1.0);
    var cb = u.clip_from_world * vec4<f32>(b, 1.0);
    var col_a = color_a;
    var col_b = color_b;
    if ca.z < 0.0 && cb.z < 0.0 {
        // Entirely in front of the near plane: a degenerate, clipped quad.
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        out.color = vec4<f32>(0.0);
        out.across = 0.0;
        out.half_width = 1.0;
        return out;
    }
    // Clip against the near plane (z = 0 in wgpu clip space) before dividing by w.
    if ca.z < 0.0 {
        let t = ca.z / (ca.z - cb.z);
        ca = mix(ca, cb, t);
        col_a = mix(col_a, col_b, t);
    } else if cb.z < 0.0 {
        let t = cb.z / (cb.z - ca.z);
        cb = mix(cb, ca, t);
        col_b = mix(col_b, col_a, t);
    }

    let half_px = 0.5 * u.viewport.xy;
    let sa = ca.xy / ca.w * half_px;
    let sb = cb.xy / cb.w * half_px;
    let d = sb - sa;
    let len = length(d);
    let dir = select(vec2<f32>(1.0, 0.0), d / max(len, 1e-6), len > 1e-6);
    let normal = vec2<f32>(-dir.y, dir.x);

    let width = max(width_px, 1.0);
    // One extra pixel for the anti-aliased edge.
    let hw = 0.5 * width + 1.0;
    // Square caps on wide lines close the gaps at polyline joints; thin (trail) lines get none
    // so their translucent joints do not double up.
    let cap = select(0.0, 0.5 * width, width >= 3.0);

    let c = select(ca, cb, at_b);
    let s = select(sa, sb, at_b);
    let along = select(-1.0, 1.0, at_b);
    let p = s + normal * side * hw + dir * along * cap;
    out.clip = vec4<f32>(p / half_px * c.w, c.z, c.w);
    out.color = select(col_a, col_b, at_b);
    // Lines thinner than a pixel are drawn one pixel wide and fainter.
    out.color.a = out.color.a * min(width_px, 1.0);
    out.across = side * hw;
    out.half_width = 0.5 * width;
    return out;
}

@vertex
fn vs_line(v: LineIn) -> LineOut {
    return expand_line(v.vertex, v.a.xyz, v.b.xyz, v.color_a, v.color_b, v.a.w);
}

// Rings (equilibrium points): one instance per ring, the circle generated here so that
// thousands of rings cost one small instance each. Must match `RING_SEGMENTS` in frame.rs.
const RING_SEGMENTS: u32 = 32u;

struct RingIn {
    @builtin(vertex_index) vertex: u32,
    // xyz: centre [m]; w: radius [m].
    @location(0) centre: vec4<f32>,
    @location(1) color: vec4<f32>,
    // x: width [px]; yzw unused.
    @location(2) params: vec4<f32>,
};

@vertex
fn vs_ring(v: RingIn) -> LineOut {
    let segment = v.vertex / 6u;
    let step = 6.2831853 / f32(RING_SEGMENTS);
    let phi_a = step * f32(segment);
    let phi_b = step * f32(segment + 1u);
    let r = v.centre.w;
    let a = v.centre.xyz + r * vec3<f32>(cos(phi_a), sin(phi_a), 0.0);
    let b = v.centre.xyz + r * vec3<f32>(cos(phi_b), sin(phi_b), 0.0);
    return expand_line(v.vertex, a, b, v.color, v.color, v.params.x);
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.half_width + 0.5 - abs(in.across), 0.0, 1.0);
    let a = in.color.a * coverage;
    if a <= 0.002 {
        discard;
    }
    return vec4<f32>(encode(in.color.rgb) * a, a);
}

// ---------------------------------------------------------------------------------------------
// Translucent, flat-shaded triangles (hull faces), lit from both sides.

struct FaceIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct FaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_face(v: FaceIn) -> FaceOut {
    var out: FaceOut;
    out.clip = u.clip_from_world * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.color = v.color;
    return out;
}

@fragment
fn fs_face(in: FaceOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let key = abs(dot(n, u.light_dir.xyz));
    let rgb = in.color.rgb * (0.7 + 0.4 * key);
    let a = in.color.a;
    return vec4<f32>(encode(rgb) * a, a);
}
