// The face image, drawn at the quality tier's internal resolution, brought to its size on
// screen: one triangle over the viewport, each pixel read from the image by an exact copy
// (same size), one bilinear read, or a Catmull-Rom (bicubic) filter made of five bilinear
// reads (the 4×4 texel footprint without its corners, whose weights are tiny), which keeps the
// eyes, lashes and the face's outline sharp where bilinear would blur them.

// The image is read as the destination stores colour (decoded for an sRGB destination, the
// encoded bytes for another), so nothing is converted here.
// 0 exact copy, 1 bilinear, 2 Catmull-Rom: a constant of the pipeline, not a uniform, so that
// each pipeline is straight-line code (a software rasteriser pays dearly for texture reads
// behind a branch it cannot resolve when it compiles the shader).
override UPSCALE_MODE: u32 = 2u;

struct UpscaleParams {
    // The image's size in texels.
    source_size: vec2<f32>,
    _pad: vec2<f32>,
};

@group(3) @binding(0) var face_image: texture_2d<f32>;
@group(3) @binding(1) var face_sampler: sampler;
@group(3) @binding(2) var<uniform> up: UpscaleParams;

struct UpscaleOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_upscale(@builtin(vertex_index) i: u32) -> UpscaleOut {
    var out: UpscaleOut;
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    out.uv = vec2<f32>(x, y);
    out.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    return out;
}

fn catmull_rom(uv: vec2<f32>) -> vec3<f32> {
    let size = up.source_size;
    let p = uv * size;
    // The texel centre at or left of / above the point, and the fraction past it.
    let c = floor(p - 0.5) + 0.5;
    let f = p - c;
    let f2 = f * f;
    let f3 = f2 * f;
    // Catmull-Rom weights of the four texels around, per axis.
    let w0 = -0.5 * f3 + f2 - 0.5 * f;
    let w1 = 1.5 * f3 - 2.5 * f2 + 1.0;
    let w2 = -1.5 * f3 + 2.0 * f2 + 0.5 * f;
    let w3 = 0.5 * f3 - 0.5 * f2;
    // The middle two texels read as one bilinear tap between them.
    let w12 = w1 + w2;
    let t0 = (c - 1.0) / size;
    let t12 = (c + w2 / w12) / size;
    let t3 = (c + 2.0) / size;
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    let taps = array<vec4<f32>, 5>(
        vec4<f32>(t12.x, t0.y, w12.x * w0.y, 0.0),
        vec4<f32>(t0.x, t12.y, w0.x * w12.y, 0.0),
        vec4<f32>(t12.x, t12.y, w12.x * w12.y, 0.0),
        vec4<f32>(t3.x, t12.y, w3.x * w12.y, 0.0),
        vec4<f32>(t12.x, t3.y, w12.x * w3.y, 0.0),
    );
    for (var k = 0; k < 5; k = k + 1) {
        let t = taps[k];
        sum = sum + textureSampleLevel(face_image, face_sampler, t.xy, 0.0).rgb * t.z;
        weight = weight + t.z;
    }
    // The negative lobes can overshoot next to sharp edges.
    return clamp(sum / weight, vec3<f32>(0.0), vec3<f32>(1.0));
}

@fragment
fn fs_upscale(in: UpscaleOut) -> @location(0) vec4<f32> {
    var c: vec3<f32>;
    if (UPSCALE_MODE == 0u) {
        let texel = vec2<i32>(floor(in.uv * up.source_size));
        let max_texel = vec2<i32>(up.source_size) - vec2<i32>(1);
        c = textureLoad(face_image, clamp(texel, vec2<i32>(0), max_texel), 0).rgb;
    } else if (UPSCALE_MODE == 1u) {
        c = textureSampleLevel(face_image, face_sampler, in.uv, 0.0).rgb;
    } else {
        c = catmull_rom(in.uv);
    }
    return vec4<f32>(c, 1.0);
}
