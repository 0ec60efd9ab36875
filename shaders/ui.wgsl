// The window's panels, text and widgets: egui's triangles, in screen points, coloured by their
// vertices (sRGB, premultiplied alpha) and a texture (egui's font atlas, or a user image).
// Straight-line code: one texture read and one multiply a pixel, no branch, which a software
// rasteriser draws as fast as it draws anything. Blending happens on the gamma-encoded values,
// as egui intends; on an sRGB target the result is decoded so that the hardware's encoding
// gives the same bytes back.
//
// Not prefixed with common.wgsl: it shares nothing with the head's shaders.

// 1 when the colour target is an sRGB format (the hardware encodes on write).
override LINEAR_TARGET: bool = false;

struct UiScreen {
    // The target's size in points.
    size: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> screen: UiScreen;
@group(1) @binding(0) var ui_texture: texture_2d<f32>;
@group(1) @binding(1) var ui_sampler: sampler;

struct UiOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_ui(
    @location(0) pos: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: u32,
) -> UiOut {
    var out: UiOut;
    out.clip = vec4<f32>(
        2.0 * pos.x / screen.size.x - 1.0,
        1.0 - 2.0 * pos.y / screen.size.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    // Bytes r, g, b, a, lowest first.
    out.color = unpack4x8unorm(color);
    return out;
}

// sRGB's transfer function, decoding (gamma-encoded 0-1 to linear 0-1).
fn decode_srgb(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

@fragment
fn fs_ui(in: UiOut) -> @location(0) vec4<f32> {
    let c = in.color * textureSample(ui_texture, ui_sampler, in.uv);
    if LINEAR_TARGET {
        return vec4<f32>(decode_srgb(c.rgb), c.a);
    }
    return c;
}

// The cache of the panels (see `UiPainter`): a triangle over the whole target.
struct FullOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_full(@builtin(vertex_index) i: u32) -> FullOut {
    var out: FullOut;
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    out.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    return out;
}

// Empties part of the cache (within the scissor rectangle) before it is drawn again.
@fragment
fn fs_clear() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}

// The cached panels over the target, each pixel its texel (premultiplied, blended as the
// panels' own triangles would have been: "over" is associative).
@fragment
fn fs_blit(in: FullOut) -> @location(0) vec4<f32> {
    return textureLoad(ui_texture, vec2<i32>(in.clip.xy), 0);
}
