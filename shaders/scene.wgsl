// HVCMM scene shaders: the part (indexed, smooth or flat), lit coloured solids, and
// screen-width line segments. Colours are linear; the target format applies sRGB.

struct Globals {
    view_proj: mat4x4<f32>,
    model: mat4x4<f32>,
    // xyz: eye position (machine frame).
    eye: vec4<f32>,
    // The part's colour.
    color: vec4<f32>,
    // x, y: viewport size in pixels; z: 1 for flat shading; w: unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

struct LitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_part(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> LitOut {
    var out: LitOut;
    let w = g.model * vec4<f32>(position, 1.0);
    out.clip = g.view_proj * w;
    out.world = w.xyz;
    out.normal = (g.model * vec4<f32>(normal, 0.0)).xyz;
    out.color = g.color;
    return out;
}

@vertex
fn vs_solid(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
) -> LitOut {
    var out: LitOut;
    out.clip = g.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    out.color = color;
    return out;
}

@fragment
fn fs_lit(in: LitOut) -> @location(0) vec4<f32> {
    // Facet normal from screen-space derivatives (flat shading), computed unconditionally
    // so the derivatives stay in uniform control flow.
    let facet = cross(dpdx(in.world), dpdy(in.world));
    var n = in.normal;
    if (g.params.z > 0.5 || dot(n, n) < 1e-12) {
        n = facet;
    }
    n = normalize(n);
    let v = normalize(g.eye.xyz - in.world);
    // Two-sided: light whichever face we see.
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    // A headlight a little above the eye, plus a fill light from above.
    let key = normalize(v + vec3<f32>(0.0, 0.0, 0.35));
    let diffuse = max(dot(n, key), 0.0);
    let fill = max(dot(n, vec3<f32>(0.0, 0.0, 1.0)), 0.0) * 0.15;
    let h = normalize(key + v);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * 0.25;
    let rgb = in.color.rgb * (0.22 + 0.7 * diffuse + fill) + vec3<f32>(spec);
    return vec4<f32>(rgb, in.color.a);
}

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_line(
    @location(0) a: vec3<f32>,
    @location(1) at_end: f32,
    @location(2) b: vec3<f32>,
    @location(3) side: f32,
    @location(4) color: vec4<f32>,
    @location(5) width: f32,
) -> LineOut {
    var out: LineOut;
    let ca = g.view_proj * vec4<f32>(a, 1.0);
    let cb = g.view_proj * vec4<f32>(b, 1.0);
    let vp = g.params.xy;
    let wa = max(ca.w, 1e-6);
    let wb = max(cb.w, 1e-6);
    var dir = (cb.xy / wb - ca.xy / wa) * vp;
    if (dot(dir, dir) < 1e-12) {
        dir = vec2<f32>(1.0, 0.0);
    }
    dir = normalize(dir);
    let perp = vec2<f32>(-dir.y, dir.x);
    var c = ca;
    if (at_end > 0.5) {
        c = cb;
    }
    // Pixels to NDC: 2 / viewport.
    let offset = perp * side * width / vp;
    // A small depth bias keeps lines in front of the surfaces they run along.
    out.clip = vec4<f32>(c.xy + offset * c.w, c.z - 2e-4 * c.w, c.w);
    out.color = color;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return in.color;
}
