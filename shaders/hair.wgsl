// Eyelash cards: dark strands. The cards' u runs along the lid (p0.x hairs from 0 to 1) and v
// from the root (0) to the tips (1); each hair thins toward its tip (p0.y) and the hairs are
// of different lengths. Lashes below the eye's centre (p1.xyz, when p1.w is 1) are the lower
// lid's: fewer and shorter. Each hair is thin and thins out toward its tip, so that at a few
// pixels per millimetre the lashes read as a soft dark fringe over a dark line at their roots,
// not as black spikes. Coverage becomes MSAA coverage (alpha to coverage), so the strands stay
// soft.

@fragment
fn fs_hair(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.world_normal);
    if (!front) {
        n = -n;
    }
    let lower = part.p1.w > 0.5 && in.rest.y < part.p1.y;
    var count = part.p0.x;
    var reach = 1.0;
    var keep = 0.15;
    if (lower) {
        count = part.p0.x * 0.6;
        reach = 0.55;
        keep = 0.45;
    }
    // Hairs lean a little as they grow, each its own way, and curl toward the outer corner,
    // more toward the tips; neighbours gather in small clumps.
    let hair = floor(in.uv.x * count);
    let jitter = hash3(vec3<f32>(hair, 1.0, 0.0));
    let clump = floor(hair / 4.0);
    let curl = (0.5 + 1.5 * in.uv.x) * in.uv.y * in.uv.y;
    let gather = (hash3(vec3<f32>(clump, 4.0, 0.0)) - 0.5) * 1.2 * in.uv.y;
    let lean = (hash3(vec3<f32>(hair, 2.0, 0.0)) - 0.5) * 0.6 * in.uv.y - curl + gather;
    let u = in.uv.x * count + lean;
    let x = abs(fract(u) - 0.5) * 2.0;
    let width = 0.5 * (1.0 - part.p0.y * in.uv.y);
    var alpha = 1.0 - smoothstep(width * 0.2, width, x);
    // Thinner toward the tip: less and less of a pixel is hair.
    alpha = alpha * mix(0.85, 0.25, in.uv.y);
    // Hairs of different lengths, and a few gaps.
    let len = reach * (0.5 + 0.5 * jitter);
    alpha = alpha * (1.0 - smoothstep(len - 0.1, len, in.uv.y));
    alpha = alpha * step(keep, hash3(vec3<f32>(hair, 3.0, 0.0)));
    // The roots make a continuous dark line along the lid, soft at its outer edge.
    alpha = max(alpha, 0.9 * (1.0 - smoothstep(0.03, 0.16, in.uv.y)));
    alpha = alpha * part.albedo.a;
    let v = normalize(g.camera_pos.xyz - in.world_pos);
    var light = vec3<f32>(0.0);
    for (var i = 0; i < LIGHT_COUNT; i = i + 1) {
        let l = g.light_dir[i].xyz;
        light = light + g.light_color[i].rgb * (wrap_diffuse(dot(n, l), part.surface.z) + ggx(n, v, l, part.surface.x, part.surface.y));
    }
    var c = finish(part.albedo.rgb * (light + hemisphere(n)));
    c.a = alpha;
    return c;
}
