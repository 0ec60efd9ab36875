// Teeth and tongue: enamel (ivory, slightly translucent at the edges, glossy) and the tongue
// (pink, wet, papillae bumps, subsurface). Both darken with depth inside the mouth.
//
// Part parameters: p1.x bump depth (m), p1.y bump cells per metre. The teeth's block also
// holds (see `teeth_block` in src/render/draw/prepared.rs) p0: the biting edge's height at
// rest, the row (+1 upper, -1 lower), the crown height and the gaps' half-width; p1.z the light
// left in a gap, p1.w the translucent edge's height; p2, p3 the gaps' distances from the
// midline; p4 the gum colour; scatter the translucent edge's colour.

fn lit_surface(in: SurfaceOut, n: vec3<f32>, albedo: vec3<f32>, scatter_amount: f32) -> vec3<f32> {
    let v = normalize(g.camera_pos.xyz - in.world_pos);
    let shadow = shadow_at(in.world_pos, n);
    var diffuse = vec3<f32>(0.0);
    var spec = vec3<f32>(0.0);
    for (var i = 0; i < LIGHT_COUNT; i = i + 1) {
        let l = g.light_dir[i].xyz;
        var s = 1.0;
        if (g.light_dir[i].w > 0.5) {
            s = shadow;
        }
        let color = g.light_color[i].rgb;
        let ndl = dot(n, l);
        let soft = wrap_diffuse(ndl, part.surface.z);
        let bleed = max(wrap_diffuse(ndl, part.surface.z + 0.3) - soft, 0.0);
        diffuse = diffuse + color * (vec3<f32>(soft) + part.scatter.rgb * bleed * scatter_amount) * s;
        spec = spec + color * ggx(n, v, l, part.surface.x, part.surface.y) * s;
    }
    let ambient = hemisphere(n) * in.bake.x;
    let color = albedo * (diffuse + ambient) + spec;
    return color * mouth_light(in.head_pos, in.bake.z);
}

@fragment
fn fs_teeth(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.world_normal);
    if (!front) {
        n = -n;
    }
    if (PORES) {
        n = bumped(n, in.world_pos, (value_noise(in.rest * part.p1.y) - 0.5) * part.p1.x);
    }
    // Enamel is a little greyer and more translucent toward the biting edge and between teeth;
    // above the crowns (below them on the lower row) is the gum.
    let mottle = value_noise(in.rest * 900.0);
    var albedo = part.albedo.rgb * (0.9 + 0.12 * mottle);
    let from_edge = (in.rest.y - part.p0.x) * part.p0.y;
    let edge = 1.0 - smoothstep(0.0, part.p1.w, from_edge);
    albedo = mix(albedo, part.scatter.rgb, 0.6 * edge);
    let ax = abs(in.rest.x);
    var gap = 1.0;
    for (var k = 0; k < 4; k = k + 1) {
        gap = min(gap, min(abs(ax - part.p2[k]), abs(ax - part.p3[k])) / part.p0.w);
    }
    // The gaps are open at the biting edge and close toward the gum.
    let shade = mix(part.p1.z, 1.0, smoothstep(0.0, 1.0, gap));
    albedo = albedo * mix(shade, 1.0, 0.5 * smoothstep(0.3, 1.0, from_edge / part.p0.z));
    let gum = smoothstep(part.p0.z - 0.6 * part.p1.w, part.p0.z + 0.6 * part.p1.w, from_edge);
    albedo = mix(albedo, part.p4.rgb, gum);
    return finish(lit_surface(in, n, albedo, 0.4));
}

@fragment
fn fs_tongue(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.world_normal);
    if (!front) {
        n = -n;
    }
    if (PORES) {
        n = bumped(n, in.world_pos, (value_noise(in.rest * part.p1.y) - 0.5) * part.p1.x);
    }
    let albedo = part.albedo.rgb * (0.85 + 0.3 * value_noise(in.rest * 1500.0));
    return finish(lit_surface(in, n, albedo, 1.0));
}

// Skull and mandible in the debug views: plain bone.
@fragment
fn fs_bone(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.world_normal);
    if (!front) {
        n = -n;
    }
    let v = normalize(g.camera_pos.xyz - in.world_pos);
    var diffuse = vec3<f32>(0.0);
    for (var i = 0; i < 3; i = i + 1) {
        diffuse = diffuse + g.light_color[i].rgb * wrap_diffuse(dot(n, g.light_dir[i].xyz), part.surface.z);
    }
    let spec = g.light_color[0].rgb * ggx(n, v, g.light_dir[0].xyz, part.surface.x, part.surface.y);
    return finish(part.albedo.rgb * (diffuse + hemisphere(n)) + spec);
}
