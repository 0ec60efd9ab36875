// Shared by every shader of the head renderer (prepended to each file): the per-frame globals,
// the per-part uniform, the surface vertex layout, lighting helpers and the output transform.
// Colours are linear light; positions are metres.

struct Globals {
    view_proj: mat4x4<f32>,
    world_from_head: mat4x4<f32>,
    normal_world_from_head: mat4x4<f32>,
    shadow_view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // Direction toward each light (world); w = 1 for the light that casts the shadow.
    light_dir: array<vec4<f32>, 3>,
    // Colour times intensity.
    light_color: array<vec4<f32>, 3>,
    sky: vec4<f32>,
    ground: vec4<f32>,
    // The mouth in head space: origin (where the lips meet) and w = 1 when known.
    mouth_origin: vec4<f32>,
    // Outward axis of the mouth; w = half the mouth's width.
    mouth_forward: vec4<f32>,
    // x: depth falloff (m), y: darkest light left, z: a small depth before darkening starts.
    mouth_params: vec4<f32>,
    // One tint per skin region: linear rgb and strength.
    tint: array<vec4<f32>, 4>,
    bg_top: vec4<f32>,
    bg_bottom: vec4<f32>,
    // x: exposure, y: 1 to encode sRGB in the shader (non-sRGB target), z: vignette,
    // w: one shadow-map texel in uv.
    params: vec4<f32>,
    // Viewport width, height in pixels; z: view mode (0 shaded, 1 wire, 2 skull, 3 muscles).
    viewport: vec4<f32>,
    // x: the shadow map's depth range (m), y: softness (light size over distance),
    // z: one shadow-map texel (m), w: spacing of the fixed filter's taps (texels).
    shadow_params: vec4<f32>,
};

struct Part {
    head_from_part: mat4x4<f32>,
    normal_head_from_part: mat4x4<f32>,
    // Linear albedo; w: alpha for line colours.
    albedo: vec4<f32>,
    // x: roughness, y: reflectance at normal incidence, z: diffuse wrap, w: translucency.
    surface: vec4<f32>,
    // Subsurface colour; w: thickness (m) at which translucency has faded.
    scatter: vec4<f32>,
    // Material-specific parameters.
    p0: vec4<f32>,
    p1: vec4<f32>,
    p2: vec4<f32>,
    p3: vec4<f32>,
    p4: vec4<f32>,
};

// The quality tier's switches: pipeline-overridable constants that the renderer sets from the
// tier (`[quality]` in `assets/render/look.toml`); the defaults are the `high` tier. Branches on
// them are resolved when the pipeline is built, so a tier pays only for what it draws.
// How the key light's shadow is found: 0 none (the baked ambient occlusion only), 1 a fixed
// smooth filter of nine bilinear comparisons, 2 the soft shadow (blocker search, wide filter).
override SHADOW_TECHNIQUE: u32 = 2u;
// Lights summed, of the rig's three (key, fill, rim; the first ones are kept).
override LIGHT_COUNT: i32 = 3;
// Specular lobes of the skin: 2 a broad layer and a tighter sheen, 1 the broad layer alone.
override SPECULAR_LOBES: i32 = 2;
// The skin's subsurface terms (red bleed, warm shadows, light through thin parts).
override SUBSURFACE: bool = true;
// Fine bumps: the skin's pores, the teeth's and the tongue's.
override PORES: bool = true;

@group(0) @binding(0) var<uniform> g: Globals;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;
@group(1) @binding(0) var<uniform> part: Part;
@group(2) @binding(0) var skin_color: texture_2d<f32>;
@group(2) @binding(1) var skin_regions: texture_2d<f32>;
@group(2) @binding(2) var skin_sampler: sampler;

const PI: f32 = 3.14159265;

struct SurfaceIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) rest: vec3<f32>,
    // x: ambient occlusion, y: thickness (m), z: inside the mouth (0..1).
    @location(4) bake: vec3<f32>,
    // Skin folds: xyz the direction of compression (rest frame), w how much (0 at rest).
    @location(5) fold: vec4<f32>,
};

struct SurfaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) world_normal: vec3<f32>,
    @location(2) head_pos: vec3<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) rest: vec3<f32>,
    @location(5) bake: vec3<f32>,
    @location(6) fold: vec4<f32>,
};

fn surface_vertex(v: SurfaceIn) -> SurfaceOut {
    var out: SurfaceOut;
    let head_pos = (part.head_from_part * vec4<f32>(v.position, 1.0)).xyz;
    let world = g.world_from_head * vec4<f32>(head_pos, 1.0);
    let n_head = (part.normal_head_from_part * vec4<f32>(v.normal, 0.0)).xyz;
    out.world_normal = (g.normal_world_from_head * vec4<f32>(n_head, 0.0)).xyz;
    out.world_pos = world.xyz;
    out.head_pos = head_pos;
    out.clip = g.view_proj * world;
    out.uv = v.uv;
    out.rest = v.rest;
    out.bake = v.bake;
    out.fold = v.fold;
    return out;
}

@vertex
fn vs_surface(v: SurfaceIn) -> SurfaceOut {
    return surface_vertex(v);
}

// The shadow-casting light's direction (the first light flagged in `light_dir[i].w`).
fn shadow_light() -> vec3<f32> {
    for (var i = 0; i < 3; i = i + 1) {
        if (g.light_dir[i].w > 0.5) {
            return g.light_dir[i].xyz;
        }
    }
    return g.light_dir[0].xyz;
}

// Soft shadow from the shadow map, with penumbrae that widen with the distance between the
// shadow's caster and where it falls (a softbox, not a point): a blocker search finds how far
// the occluders are, then bilinear comparison taps spread over the penumbra. The blocker search
// covers the widest penumbra the filter can take, so every point that the filter would see
// partly shadowed finds its caster: a narrower search cuts the outer part of wide penumbrae
// (the nose's shadow on the cheek) off in a hard edge. The lookup moves out along the normal,
// more at grazing light, and the shadow fades out toward the terminator, where the smooth
// shading and the faceted caster disagree.
fn shadow_at(world_pos: vec3<f32>, world_normal: vec3<f32>) -> f32 {
    return shadow_and_penumbra(world_pos, world_normal).x;
}

// The shadow (x: the light's fraction left) and the width of the penumbra there (y, metres;
// 0 in full light).
fn shadow_and_penumbra(world_pos: vec3<f32>, world_normal: vec3<f32>) -> vec2<f32> {
    if (SHADOW_TECHNIQUE == 0u) {
        return vec2<f32>(1.0, 0.0);
    }
    let ndl = dot(world_normal, shadow_light());
    let offset = 0.0006 + 0.0025 * (1.0 - clamp(ndl, 0.0, 1.0));
    let p = g.shadow_view_proj * vec4<f32>(world_pos + world_normal * offset, 1.0);
    let ndc = p.xyz / p.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || ndc.z > 1.0) {
        return vec2<f32>(1.0, 0.0);
    }
    let size = vec2<f32>(textureDimensions(shadow_map));
    let texel = g.params.w;
    let texel_m = max(g.shadow_params.z, 1e-6);
    if (SHADOW_TECHNIQUE == 1u) {
        return shadow_fixed(uv, ndc.z, ndl, texel, texel_m);
    }
    // The widest penumbra, in shadow-map texels: that of casters 3 cm away (the nose over the
    // cheek), at most 24 texels.
    let widest = clamp(0.03 * g.shadow_params.y / texel_m, 1.0, 24.0);
    // The search turns from point to point like the filter below, so that its gaps move; 32
    // taps over the widest penumbra find a caster as often as 8 did over a third of it.
    let spin = hash3(world_pos * 4000.0) * 6.2832;
    var blockers = 0.0;
    var found = 0.0;
    // Tap i lies at the angle spin + i × the golden angle: each direction is the one before
    // turned by the golden angle (no sine or cosine per tap, which a software renderer pays
    // for dearly).
    let turn = vec2<f32>(cos(2.39996), sin(2.39996));
    let first = vec2<f32>(cos(spin), sin(spin));
    var dir = first;
    for (var i = 0; i < 32; i = i + 1) {
        let o = dir * sqrt((f32(i) + 0.5) / 32.0) * widest;
        dir = vec2<f32>(dir.x * turn.x - dir.y * turn.y, dir.x * turn.y + dir.y * turn.x);
        let c = clamp(vec2<i32>(uv * size + o), vec2<i32>(0), vec2<i32>(size) - 1);
        let d = textureLoad(shadow_map, c, 0);
        if (d < ndc.z - 0.002) {
            blockers = blockers + d;
            found = found + 1.0;
        }
    }
    if (found < 0.5) {
        return vec2<f32>(1.0, 0.0);
    }
    let distance_m = (ndc.z - blockers / found) * g.shadow_params.x;
    let radius = clamp(distance_m * g.shadow_params.y / texel_m, 1.0, widest);
    // The tap pattern turns from point to point, so the taps give fine grain, not bands; 48
    // of them keep the grain of a wide penumbra fine enough not to read as speckled skin
    // (8 did).
    var sum = 0.0;
    dir = first;
    for (var i = 0; i < 48; i = i + 1) {
        let o = dir * sqrt((f32(i) + 0.5) / 48.0) * radius * texel;
        dir = vec2<f32>(dir.x * turn.x - dir.y * turn.y, dir.x * turn.y + dir.y * turn.x);
        sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + o, ndc.z);
    }
    let s = mix(1.0, sum / 48.0, smoothstep(0.0, 0.25, ndl));
    return vec2<f32>(s, 2.0 * radius * texel_m);
}

// The cheap shadow: nine bilinear comparisons on a 3×3 grid, weighted 1-2-1 in each direction
// (a smooth tent), spread `shadow_params.w` texels apart: every shadow edge gets the same soft
// penumbra, a few texels wide, without a blocker search.
fn shadow_fixed(uv: vec2<f32>, depth: f32, ndl: f32, texel: f32, texel_m: f32) -> vec2<f32> {
    let step = g.shadow_params.w * texel;
    var sum = 0.0;
    for (var y = -1; y <= 1; y = y + 1) {
        for (var x = -1; x <= 1; x = x + 1) {
            let w = f32((2 - abs(x)) * (2 - abs(y)));
            let o = vec2<f32>(f32(x), f32(y)) * step;
            sum = sum + w * textureSampleCompareLevel(shadow_map, shadow_sampler, uv + o, depth);
        }
    }
    let s = mix(1.0, sum / 16.0, smoothstep(0.0, 0.25, ndl));
    return vec2<f32>(s, (2.0 * g.shadow_params.w + 1.0) * texel_m);
}

// GGX specular times n·l, with Smith visibility and Schlick Fresnel.
fn ggx(n: vec3<f32>, v: vec3<f32>, l: vec3<f32>, roughness: f32, f0: f32) -> f32 {
    let h = normalize(v + l);
    let nl = max(dot(n, l), 0.0);
    let nv = max(dot(n, v), 1e-4);
    let nh = max(dot(n, h), 0.0);
    let vh = max(dot(v, h), 0.0);
    let a = max(roughness * roughness, 1e-3);
    let a2 = a * a;
    let d = a2 / (PI * pow2(nh * nh * (a2 - 1.0) + 1.0));
    let k = a * 0.5;
    let vis = 1.0 / ((nl * (1.0 - k) + k) * (nv * (1.0 - k) + k) * 4.0);
    let f = f0 + (1.0 - f0) * pow5(1.0 - vh);
    return d * vis * f * nl;
}

// Lambert wrapped past the terminator by `w`, energy-normalised.
fn wrap_diffuse(ndl: f32, w: f32) -> f32 {
    return max((ndl + w) / ((1.0 + w) * (1.0 + w)), 0.0);
}

fn hemisphere(n: vec3<f32>) -> vec3<f32> {
    return mix(g.ground.rgb, g.sky.rgb, n.y * 0.5 + 0.5);
}

// Light left at a point inside the mouth: falls off with depth behind the lips.
fn mouth_light(head_pos: vec3<f32>, inside: f32) -> f32 {
    if (g.mouth_origin.w < 0.5 || inside <= 0.0) {
        return 1.0;
    }
    let d = head_pos - g.mouth_origin.xyz;
    let depth = -dot(d, g.mouth_forward.xyz) - g.mouth_params.z;
    let k = max(exp(-max(depth, 0.0) / g.mouth_params.x), g.mouth_params.y);
    return mix(1.0, k, clamp(inside, 0.0, 1.0));
}

// Whole powers by multiplication: a software rasteriser computes `pow` as an exponential of a
// logarithm, many times the cost (the fold pattern alone raised 26 a pixel).
fn pow2(x: f32) -> f32 {
    return x * x;
}

fn pow3(x: f32) -> f32 {
    return x * x * x;
}

fn pow5(x: f32) -> f32 {
    let x2 = x * x;
    return x2 * x2 * x;
}

fn pow12(x: f32) -> f32 {
    let x4 = (x * x) * (x * x);
    return x4 * x4 * x4;
}

fn hash3(p: vec3<f32>) -> f32 {
    let q = vec3<u32>(vec3<i32>(floor(p)) + vec3<i32>(4096));
    var h = q.x * 0x8da6b343u ^ q.y * 0xd8163841u ^ q.z * 0xcb1ab31fu;
    h = h ^ (h >> 13u);
    h = h * 0x5bd1e995u;
    h = h ^ (h >> 15u);
    return f32(h & 0xffffffu) / 16777216.0;
}

fn value_noise(p: vec3<f32>) -> f32 {
    let f = floor(p);
    var t = p - f;
    t = t * t * (3.0 - 2.0 * t);
    let a = mix(hash3(f), hash3(f + vec3<f32>(1.0, 0.0, 0.0)), t.x);
    let b = mix(hash3(f + vec3<f32>(0.0, 1.0, 0.0)), hash3(f + vec3<f32>(1.0, 1.0, 0.0)), t.x);
    let c = mix(hash3(f + vec3<f32>(0.0, 0.0, 1.0)), hash3(f + vec3<f32>(1.0, 0.0, 1.0)), t.x);
    let d = mix(hash3(f + vec3<f32>(0.0, 1.0, 1.0)), hash3(f + vec3<f32>(1.0, 1.0, 1.0)), t.x);
    return mix(mix(a, b, t.y), mix(c, d, t.y), t.z);
}

// The normal `n` at `world_pos` bent by a bump height field `height` (metres), from their
// screen-space derivatives (Mikkelsen's surface gradient, 2010): one noise lookup per pixel
// instead of four. Must be called in uniform control flow.
fn bumped(n: vec3<f32>, world_pos: vec3<f32>, height: f32) -> vec3<f32> {
    return normalize(n - surface_slope(n, world_pos, height));
}

// As `bumped`, with the normal tilted by at most the angle whose tangent is `steepest`.
fn bumped_within(n: vec3<f32>, world_pos: vec3<f32>, height: f32, steepest: f32) -> vec3<f32> {
    var slope = surface_slope(n, world_pos, height);
    let l = length(slope);
    if (l > steepest) {
        slope = slope * (steepest / l);
    }
    return normalize(n - slope);
}

// The slope of a height field over the surface (its gradient along the surface, from the
// screen-space derivatives of position and height), zero where the surface is seen edge-on.
fn surface_slope(n: vec3<f32>, world_pos: vec3<f32>, height: f32) -> vec3<f32> {
    let dpx = dpdx(world_pos);
    let dpy = dpdy(world_pos);
    let dhx = dpdx(height);
    let dhy = dpdy(height);
    let r1 = cross(dpy, n);
    let r2 = cross(n, dpx);
    let det = dot(dpx, r1);
    if (abs(det) < 1e-20) {
        return vec3<f32>(0.0);
    }
    return sign(det) * (dhx * r1 + dhy * r2) / abs(det);
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

// Tone mapping that keeps colours as they are up to about 0.76 and rolls the highlights off
// toward white (the Khronos "PBR Neutral" operator), so skin keeps its hue in the light.
fn neutral_tone(c: vec3<f32>) -> vec3<f32> {
    let start = 0.76;
    let desaturation = 0.15;
    let lo = min(c.r, min(c.g, c.b));
    var offset = 0.04;
    if (lo < 0.08) {
        offset = lo - 6.25 * lo * lo;
    }
    let x = c - offset;
    let peak = max(x.r, max(x.g, x.b));
    if (peak < start) {
        return x;
    }
    let d = 1.0 - start;
    let new_peak = 1.0 - d * d / (peak + d - start);
    let y = x * (new_peak / peak);
    let k = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(y, vec3<f32>(new_peak), k);
}

// Exposure, tone mapping, and sRGB encoding when the target does not do it.
// The backdrop's colour at `uv` (0 to 1 across the viewport, down): a vertical gradient with a
// soft vignette, encoded as `finish` encodes. The skin fades into it where the neck was cut.
fn backdrop(uv: vec2<f32>) -> vec3<f32> {
    var c = mix(g.bg_top.rgb, g.bg_bottom.rgb, smoothstep(0.0, 1.0, uv.y));
    let d = uv - vec2<f32>(0.5, 0.42);
    let vig = 1.0 - g.params.z * smoothstep(0.25, 0.85, length(d * vec2<f32>(1.0, 1.15)));
    c = c * vig;
    // The backdrop is not tone-mapped: it is already a display colour; only encoded.
    var y = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    if (g.params.y > 0.5) {
        y = linear_to_srgb(y);
    }
    return y;
}

fn finish(c: vec3<f32>) -> vec4<f32> {
    let x = max(c * g.params.x, vec3<f32>(0.0));
    var y = clamp(neutral_tone(x), vec3<f32>(0.0), vec3<f32>(1.0));
    if (g.params.y > 0.5) {
        y = linear_to_srgb(y);
    }
    return vec4<f32>(y, 1.0);
}
