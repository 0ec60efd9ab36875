// Skin: the generated colour texture with region tints, soft wrap-around diffuse, subsurface
// bleed (red light reaching past the terminator and into shadow edges, light through thin
// parts), a broad specular layer with a tighter oily sheen, fine pore bumps, baked ambient
// occlusion, and darkening with depth inside the mouth.
//
// Part parameters: p0.xy UV of the texture's corner, p0.zw its inverse size;
// p1.x pore depth (m), p1.y pore cells per metre, p1.z/p1.w rest heights where the neck is
// the backdrop (the top of its cut) / fully drawn; p2.x how far red light travels under the skin into a shadow (m);
// p3.x fold depth (m), p3.y fold lines per metre, p3.z/p3.w compression where folds begin /
// are full; p4.x how much darker the bottom of a fold is, p4.y the steepest a fold's side
// may tilt the normal (tangent of the angle).

// How deep into a fold a point of the rest surface lies (0 between folds, 1 at a fold's
// bottom), for folds across `dir` (the direction of compression, either sign), `lines_per_m`
// of them a metre. The lines are laid along fixed directions of the head (the three axes, the
// six face and four body diagonals of a cube), each weighted by how near it is to `dir`: a
// line pattern along one direction that turned with `dir` would crowd and shear its lines
// wherever the direction turns, the more the farther from the head's origin. Where the lines
// come closer than two pixels they fade to their mean, so they never alias.
fn fold_crease(rest: vec3<f32>, dir: vec3<f32>, lines_per_m: f32) -> f32 {
    let d = dir / max(length(dir), 1e-6);
    let s = 0.57735;
    let h = 0.70711;
    var axes = array<vec3<f32>, 13>(
        vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0),
        vec3<f32>(h, h, 0.0), vec3<f32>(h, -h, 0.0), vec3<f32>(h, 0.0, h),
        vec3<f32>(h, 0.0, -h), vec3<f32>(0.0, h, h), vec3<f32>(0.0, h, -h),
        vec3<f32>(s, s, s), vec3<f32>(s, s, -s), vec3<f32>(s, -s, s), vec3<f32>(-s, s, s),
    );
    var sum = 0.0;
    var weight = 0.0;
    for (var k = 0; k < 13; k = k + 1) {
        let c = abs(dot(d, axes[k]));
        let w = pow12(c);
        let line = pow3(0.5 + 0.5 * cos(2.0 * PI * dot(rest, axes[k]) * lines_per_m));
        sum = sum + w * line;
        weight = weight + w;
    }
    let crease = sum / max(weight, 1e-6);
    // Cycles per pixel; the mean of the line profile is 5/16.
    let per_pixel = length(fwidth(rest)) * lines_per_m;
    return mix(crease, 0.3125, smoothstep(0.25, 0.5, per_pixel));
}

@fragment
fn fs_skin(in: SurfaceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let tex_uv = (in.uv - part.p0.xy) * part.p0.zw;
    let painted = textureSample(skin_color, skin_sampler, tex_uv);
    var albedo = painted.rgb;
    // Lips and the inside of the mouth are glossier, hair and brows duller.
    let gloss = painted.a * 2.0;
    let regions = textureSample(skin_regions, skin_sampler, tex_uv);
    for (var i = 0; i < 4; i = i + 1) {
        albedo = mix(albedo, g.tint[i].rgb, clamp(regions[i] * g.tint[i].a, 0.0, 1.0));
    }

    var n_smooth = normalize(in.world_normal);
    if (!front) {
        n_smooth = -n_smooth;
    }
    // Folds where the skin is compressed: grooves across the direction of compression, laid
    // out on the rest surface, as deep as the compression is strong. Diffuse light sees them.
    let fold_amount = smoothstep(part.p3.z, part.p3.w, in.fold.w);
    let crease = fold_crease(in.rest, in.fold.xyz, part.p3.y);
    let fold_h = -part.p3.x * fold_amount * crease;
    let n_fold = bumped_within(n_smooth, in.world_pos, fold_h, part.p4.y);
    let crease_light = 1.0 - part.p4.x * fold_amount * crease;
    // Pores bump the specular layer; diffuse light, scattered under the surface, does not see
    // them.
    var n = n_fold;
    if (PORES) {
        let pore = (value_noise(in.rest * part.p1.y) - 0.5) * part.p1.x;
        n = bumped_within(n_smooth, in.world_pos, fold_h + pore, part.p4.y);
    }
    let v = normalize(g.camera_pos.xyz - in.world_pos);
    let ao = in.bake.x;
    let thickness = in.bake.y;
    let shadow_pen = shadow_and_penumbra(in.world_pos, n_smooth);
    let shadow = shadow_pen.x;
    // Red light scattered under the skin reaches a fixed distance into a shadow, not a fixed
    // fraction of its penumbra: a wide penumbra (the nose's soft shadow on the cheek) gets a
    // thin red fringe, not a red patch that reads as a blotch on the skin.
    let fringe = clamp(part.p2.x / max(shadow_pen.y, 1e-5), 0.0, 1.0);
    // The neck fades into the backdrop above where the head was cut, so the cut never shows.
    let neck = smoothstep(part.p1.z, part.p1.w, in.rest.y);

    let rough = part.surface.x;
    let f0 = part.surface.y;
    let w = part.surface.z;
    let scatter = part.scatter.rgb;
    var diffuse = vec3<f32>(0.0);
    var spec = vec3<f32>(0.0);
    for (var i = 0; i < LIGHT_COUNT; i = i + 1) {
        let l = g.light_dir[i].xyz;
        let color = g.light_color[i].rgb;
        let ndl = dot(n_fold, l);
        var s = 1.0;
        // Red light reaches further into the shadow's edge than green and blue.
        var red = 0.0;
        if (g.light_dir[i].w > 0.5) {
            s = shadow;
            red = s * (1.0 - s) * 1.6 * fringe;
        }
        let soft = wrap_diffuse(ndl, w);
        if (SUBSURFACE) {
            let s_rgb = vec3<f32>(s) + scatter * red;
            // A narrow band past the terminator where light scattered under the skin comes out
            // red.
            let bleed = max(wrap_diffuse(ndl, w + 0.3) - soft, 0.0);
            let lit = vec3<f32>(soft) + scatter * bleed * 0.8;
            diffuse = diffuse + color * lit * s_rgb * mix(1.0, ao, 0.7);
            // Light scattered in from the lit skin around keeps shadows warm.
            diffuse = diffuse + color * vec3<f32>(0.8, 0.4, 0.25) * (1.0 - s) * soft * 0.07 * ao;
            // Light through thin parts (ears, nostrils, lids), seen against the light.
            let through = pow3(clamp(dot(v, -normalize(l + n_smooth * 0.4)), 0.0, 1.0));
            let thin = exp(-thickness / max(part.scatter.w, 1e-4));
            diffuse = diffuse + color * scatter * through * thin * part.surface.w * ao * ao;
        } else {
            diffuse = diffuse + color * (soft * s * mix(1.0, ao, 0.7));
        }
        if (SPECULAR_LOBES > 1) {
            // A broad specular layer and a tighter sheen.
            spec = spec + color * (ggx(n, v, l, rough, f0) + 0.15 * ggx(n, v, l, rough * 0.6, f0)) * s * gloss;
        } else {
            // The broad layer alone, carrying the sheen's share of the light.
            spec = spec + color * (1.15 * ggx(n, v, l, rough, f0)) * s * gloss;
        }
    }
    let ambient = hemisphere(n_fold) * ao;
    // Soft sky reflection, strongest at grazing angles.
    let fres = f0 + (1.0 - f0) * pow5(1.0 - max(dot(n, v), 0.0));
    let sky_spec = hemisphere(reflect(-v, n)) * fres * ao * 0.5 * gloss;
    var color = albedo * (diffuse + ambient) * crease_light + spec + sky_spec;
    color = color * mouth_light(in.head_pos, in.bake.z);
    let drawn = finish(color);
    return vec4<f32>(mix(backdrop(in.clip.xy / g.viewport.xy), drawn.rgb, neck), 1.0);
}
