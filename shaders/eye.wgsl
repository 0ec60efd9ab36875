// Eyes: a sclera with fine vessels toward the corners, an iris with a procedural pattern
// (radial fibres, a collarette, a dark limbal ring), a black pupil, and a wet cornea with a
// sharp highlight. The pattern is laid out in the eye's rest frame, so it turns with the gaze;
// the socket's occlusion is fixed to the head.
//
// Part parameters: p0.xyz eye centre (rest, part frame), p0.w radius; p1.x cosine of the
// iris's angular radius, p1.y cosine of the pupil's, p1.z sclera roughness;
// p2 iris colour near the pupil, p3 iris colour at the rim, p4 limbus colour; albedo is the
// sclera; scatter the vessel colour.

@fragment
fn fs_eye(in: SurfaceOut) -> @location(0) vec4<f32> {
    let d = normalize(in.rest - part.p0.xyz);
    let iris_angle = acos(clamp(part.p1.x, -1.0, 1.0));
    let pupil_angle = acos(clamp(part.p1.y, -1.0, 1.0));
    let angle = acos(clamp(d.z, -1.0, 1.0));
    let r = angle / iris_angle;
    let phi = atan2(d.y, d.x);

    // Iris: fibres around the pupil, a lighter collarette, the dark limbus at the rim.
    let fibres = value_noise(vec3<f32>(phi * 38.0, r * 4.0, 0.0)) * 0.6
        + value_noise(vec3<f32>(phi * 90.0, r * 9.0, 3.0)) * 0.4;
    var iris = mix(part.p2.rgb, part.p3.rgb, smoothstep(0.3, 0.85, r));
    iris = iris * (0.55 + 0.8 * fibres);
    iris = iris * (1.0 + 0.35 * exp(-pow2((r - 0.48) / 0.06)));
    iris = mix(iris, part.p4.rgb, smoothstep(0.78, 1.0, r));
    let pupil_r = pupil_angle / iris_angle;
    let in_pupil = 1.0 - smoothstep(pupil_r - 0.03, pupil_r + 0.03, r);
    iris = mix(iris, vec3<f32>(0.006), in_pupil);

    // Sclera: white, warmer and veined toward the corners.
    let veins = smoothstep(0.55, 0.9, value_noise(vec3<f32>(phi * 12.0, angle * 18.0, 7.0)))
        * smoothstep(0.9, 1.6, angle);
    var sclera = part.albedo.rgb * (1.0 - 0.12 * smoothstep(0.8, 1.7, angle));
    sclera = mix(sclera, part.scatter.rgb, veins * 0.45);

    let in_iris = 1.0 - smoothstep(0.97, 1.03, r);
    let albedo = mix(sclera, iris, in_iris);

    let n_geo = normalize(in.world_normal);
    let axis = normalize((g.normal_world_from_head * (part.normal_head_from_part * vec4<f32>(0.0, 0.0, 1.0, 0.0))).xyz);
    // The iris is a flat disc under the cornea; the cornea bulges in front of it.
    let n_diffuse = normalize(mix(n_geo, axis, in_iris * 0.8));
    let n_cornea = normalize(n_geo + axis * 0.3 * in_iris);
    let v = normalize(g.camera_pos.xyz - in.world_pos);
    let shadow = shadow_at(in.world_pos, n_geo);

    // The socket and lids hide the eyeball away from the opening (fixed to the head).
    let socket_dir = normalize((g.normal_world_from_head * vec4<f32>(0.0, 0.0, 1.0, 0.0)).xyz);
    var open = mix(0.35, 1.0, smoothstep(0.6, 0.97, dot(n_geo, socket_dir)));
    // The upper lid shades the top of the eye.
    let up = normalize(in.head_pos - part.p0.xyz).y;
    open = open * (1.0 - 0.45 * smoothstep(0.05, 0.45, up));

    var diffuse = vec3<f32>(0.0);
    var spec = vec3<f32>(0.0);
    for (var i = 0; i < LIGHT_COUNT; i = i + 1) {
        let l = g.light_dir[i].xyz;
        var s = 1.0;
        if (g.light_dir[i].w > 0.5) {
            s = shadow;
        }
        let color = g.light_color[i].rgb;
        diffuse = diffuse + color * wrap_diffuse(dot(n_diffuse, l), 0.2) * s;
        // The tear film: a sharp highlight over a soft one.
        spec = spec + color * (ggx(n_cornea, v, l, part.surface.x, 0.025) + 0.2 * ggx(n_geo, v, l, part.p1.z, 0.025)) * s;
    }
    let ambient = hemisphere(n_diffuse);
    var color = albedo * (diffuse + ambient) * open + spec * (0.2 + 0.8 * open);
    // The key light's softbox as a catchlight in the wet surface.
    let r_view = reflect(-v, n_cornea);
    let catchlight = smoothstep(0.984, 0.994, dot(r_view, g.light_dir[0].xyz));
    color = color + g.light_color[0].rgb * catchlight * (0.4 + 0.6 * shadow) * open * 0.5;
    // A faint reflection of the bright studio around.
    let fres = 0.025 + 0.975 * pow5(1.0 - max(dot(n_cornea, v), 0.0));
    color = color + hemisphere(reflect(-v, n_cornea)) * fres * 0.6 * open;
    return finish(color);
}
