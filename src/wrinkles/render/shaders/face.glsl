// The face program: morph targets, linear blend skinning and Eq. 5 per vertex (with Eq. 4 for
// morphs); Eq. 7-8 per fragment. Sections are selected with VERTEX_SHADER / FRAGMENT_SHADER;
// MAX_JOINTS, MAX_POSES, NUM_POSES and MORPHS come from the loader (render/shaders.py), which
// refuses to build without them.
// Mirrors wrinkles.animate (theta via the curve table, vertex_coefficients, blend_normals) and
// wrinkles.rig.character.lbs; tests hold the two together.

#ifndef MAX_JOINTS
#error MAX_JOINTS must be defined
#endif
#ifndef MAX_POSES
#error MAX_POSES must be defined
#endif
#ifndef NUM_POSES
#error NUM_POSES must be defined
#endif
#ifndef MORPHS
#error MORPHS must be defined
#endif

#if defined VERTEX_SHADER

layout(std140) uniform Joints { mat4 u_joints[MAX_JOINTS]; };
layout(std140) uniform Alphas { vec4 u_alpha[MAX_JOINTS]; };  // per joint: alpha of poses 1..4

uniform mat4 u_view_proj;
uniform int u_mode;            // 0: paper (lambda = 1 where w > 0), 1: weighted
uniform sampler2D u_curve;     // 256 x MAX_POSES, R32F: row k the modulation curve of pose k, baked
uniform int u_weight_joint;    // weights:BONE view: the skin-local joint index, or -1
uniform int u_point_grid;      // tests: draw vertex i as a point at pixel (i % W, i / W)
uniform vec2 u_viewport;

in vec3 in_position;
in vec3 in_normal;
in vec4 in_tangent;
in vec2 in_uv;
in ivec4 in_joints;
in vec4 in_weights;

#if MORPHS
// Morph targets (render/morphs.py): deltas of slot s, vertex v, attribute c at texel (s * V + v) * stride + c
// of a MORPH_WIDTH-wide RGBA32F texture; Eq. 4's c_kuv of slot s = (k, u) at texel s * V + v of an
// R32F one; the frame's lists: row 0 (slot, weight) of the deformation, row 1 (slot, weight, k) of Eq. 4.
uniform sampler2D u_morph_deltas;
uniform sampler2D u_morph_coef;
uniform sampler2D u_morph_list;
uniform int u_morph_count;
uniform int u_coef_count;
uniform int u_morph_stride;
uniform int u_morph_vertices;
in vec4 in_morph_region;  // r_vk of each reference pose: where its own displacement is large

vec3 morph_delta(int slot, int c) {
    int i = (slot * u_morph_vertices + gl_VertexID) * u_morph_stride + c;
    return texelFetch(u_morph_deltas, ivec2(i % MORPH_WIDTH, i / MORPH_WIDTH), 0).xyz;
}
#endif

out vec3 v_world;
out vec3 v_normal;
out vec4 v_tangent;
out vec2 v_uv;
out vec4 v_beta;
out float v_weight;

float curve(float a, int k) {
    // pose k's table, linear between its 256 entries, exact at x = i / 255 (two texel reads)
    float x = clamp(a, 0.0, 1.0) * 255.0;
    int i = min(int(x), 254);
    return mix(texelFetch(u_curve, ivec2(i, k), 0).r, texelFetch(u_curve, ivec2(i + 1, k), 0).r, x - float(i));
}

vec4 curve4(vec4 a) {
    // NUM_POSES is compiled in: a 2-pose rig reads the tables twice per slot, not four times
    return vec4(curve(a.x, 0), NUM_POSES > 1 ? curve(a.y, 1) : 0.0, NUM_POSES > 2 ? curve(a.z, 2) : 0.0,
                NUM_POSES > 3 ? curve(a.w, 3) : 0.0);
}

void main() {
    vec3 position = in_position;
    vec3 normal = in_normal;
    vec3 tangent = in_tangent.xyz;
#if MORPHS
    // glTF's order: the morph targets in use (non-zero weights only), then skinning
    for (int i = 0; i < u_morph_count; ++i) {
        vec2 e = texelFetch(u_morph_list, ivec2(i, 0), 0).rg;
        int slot = int(e.x);
        position += e.y * morph_delta(slot, 0);
        normal += e.y * morph_delta(slot, 1);
        if (u_morph_stride > 2) tangent += e.y * morph_delta(slot, 2);
    }
#endif
    mat4 skin = in_weights.x * u_joints[in_joints.x] + in_weights.y * u_joints[in_joints.y]
              + in_weights.z * u_joints[in_joints.z] + in_weights.w * u_joints[in_joints.w];
    vec4 world = skin * vec4(position, 1.0);
    mat3 m = mat3(skin);
    v_world = world.xyz;
    v_normal = m * normal;
    v_tangent = vec4(m * tangent, in_tangent.w);
    v_uv = in_uv;

    // Eq. 5: beta_k = clamp(sum over the vertex's joints of lambda * theta(alpha_kj), 0, 1)
    vec4 beta = vec4(0.0);
    float wsel = 0.0;
    for (int s = 0; s < 4; ++s) {
        float w = in_weights[s];
        int j = in_joints[s];
        if (j == u_weight_joint) wsel += w;
        if (w <= 0.0) continue;
        bool repeated = false;
        for (int t = 0; t < s; ++t) {
            if (in_joints[t] == j && in_weights[t] > 0.0) repeated = true;
        }
        float lambda = (u_mode == 0) ? (repeated ? 0.0 : 1.0) : w;
        beta += lambda * curve4(u_alpha[j]);
    }
    v_beta = clamp(beta, 0.0, 1.0);
#if MORPHS
    // Eq. 4 per vertex for morphs (each pose's own targets), eased, within the pose's region; the
    // larger of it and the bones' term
    vec4 am = vec4(0.0);
    for (int i = 0; i < u_coef_count; ++i) {
        vec4 e = texelFetch(u_morph_list, ivec2(i, 1), 0);
        int t = int(e.x) * u_morph_vertices + gl_VertexID;
        am[int(e.z)] += e.y * texelFetch(u_morph_coef, ivec2(t % MORPH_WIDTH, t / MORPH_WIDTH), 0).r;
    }
    v_beta = max(v_beta, curve4(clamp(am, 0.0, 1.0)) * in_morph_region);
#endif
    v_weight = wsel;

    if (u_point_grid == 1) {
        vec2 px = vec2(float(gl_VertexID % int(u_viewport.x)), float(gl_VertexID / int(u_viewport.x))) + 0.5;
        gl_Position = vec4(px / u_viewport * 2.0 - 1.0, 0.0, 1.0);
        gl_PointSize = 1.0;
    } else {
        gl_Position = u_view_proj * world;
    }
}

#elif defined FRAGMENT_SHADER

// Compile-time variants (the loader defines them): VIEW 0 shaded, 1 normals, 2 influence,
// 3 weights, 4 coefficients, 5 flash photo; WRINKLES 0/1; BLEND 0 whiteout (Eq. 8), 1 RNM.
// One program per variant keeps each lean: a software rasterizer runs every instruction of a
// shader, taken branch or not.
#ifndef VIEW
#error VIEW must be defined
#endif

uniform sampler2D u_base_color;      // sRGB texture: sampled in linear light
uniform vec4 u_base_factor;
uniform sampler2D u_normal_map;      // neutral tangent-space normal map, OpenGL convention
uniform float u_normal_scale;
uniform sampler2DArray u_wrinkles;   // wrinkle maps, two per layer: layer L holds poses 2L+1 (rg), 2L+2 (ba)
uniform int u_view_pose;             // coefficients:K
uniform vec4 u_beta_override;        // components >= 0 replace beta (the demo's photos)
uniform vec3 u_eye;
uniform vec3 u_key_dir;
uniform vec3 u_key_color;
uniform vec3 u_fill_dir;
uniform vec3 u_fill_color;
uniform vec3 u_ambient;
uniform float u_specular;

in vec3 v_world;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;
in vec4 v_beta;
in float v_weight;

out vec4 f_color;

// Colours are written in linear light: the framebuffer is sRGB (GL_FRAMEBUFFER_SRGB encodes them).
vec3 to_srgb(vec3 c) { return clamp(c, 0.0, 1.0); }

vec3 unpack_xy(vec2 rg) {
    // a two-channel tangent-space normal: z from the unit length
    vec2 xy = rg * 2.0 - 1.0;
    return vec3(xy, sqrt(max(1.0 - dot(xy, xy), 0.0)));
}

vec3 rnm(vec3 base, vec3 detail) {
    vec3 t = base + vec3(0.0, 0.0, 1.0);
    vec3 u = detail * vec3(-1.0, -1.0, 1.0);
    return normalize(t * dot(t, u) / t.z - u);
}

vec3 heat(float x) {
    x = clamp(x, 0.0, 1.0);
    return clamp(vec3(1.5 * x - 0.2, 1.8 - abs(3.0 * x - 1.5) * 1.2, 1.2 - 2.0 * x), 0.0, 1.0);
}

vec3 blend_pose(vec3 acc, vec2 rg, float w) {
    vec3 eta = vec3(0.0, 0.0, 1.0) + w * (unpack_xy(rg) - vec3(0.0, 0.0, 1.0));  // Eq. 7
#if BLEND == 0
    return vec3(acc.xy + eta.xy, acc.z * eta.z);  // Eq. 8 (normalised by the caller)
#else
    return rnm(normalize(acc), normalize(eta));
#endif
}

void main() {
    vec4 beta = mix(v_beta, u_beta_override, step(vec4(0.0), u_beta_override));
#if VIEW == 4
    float b = u_view_pose == 0 ? beta.x : u_view_pose == 1 ? beta.y : u_view_pose == 2 ? beta.z : beta.w;
    f_color = vec4(vec3(b), 1.0);  // written to a linear target by the tests (see Renderer)
#else
    vec3 n = texture(u_normal_map, v_uv).xyz * 2.0 - 1.0;
    n = vec3(n.xy * u_normal_scale, n.z);
#if WRINKLES
    // Eq. 7-8 for up to four poses, two per texture layer; a pose with beta = 0 leaves n as is
    vec4 t0 = texture(u_wrinkles, vec3(v_uv, 0.0));
    n = blend_pose(n, t0.rg, beta.x);
#if NUM_POSES > 1
    n = blend_pose(n, t0.ba, beta.y);
#endif
#if NUM_POSES > 2
    vec4 t1 = texture(u_wrinkles, vec3(v_uv, 1.0));
    n = blend_pose(n, t1.rg, beta.z);
#endif
#if NUM_POSES > 3
    n = blend_pose(n, t1.ba, beta.w);
#endif
#endif
    n = normalize(n);
    vec3 N = normalize(v_normal);
    vec3 T = normalize(v_tangent.xyz - N * dot(N, v_tangent.xyz));
    vec3 B = cross(N, T) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    vec3 nw = normalize(T * n.x + B * n.y + N * n.z);
    if (!gl_FrontFacing) nw = -nw;
#if VIEW == 1
    f_color = vec4(nw * 0.5 + 0.5, 1.0);
#else
    vec3 V = normalize(u_eye - v_world);
#if VIEW == 3
    vec3 albedo = heat(v_weight);
#elif VIEW == 2
    vec3 albedo = vec3(0.55) * (1.0 - min(beta.x + beta.y, 1.0)) + vec3(beta.x, beta.y, 0.0);
#else
    vec3 albedo = texture(u_base_color, v_uv).rgb * u_base_factor.rgb;
#endif
#if VIEW == 5
    // flash photo: the light at the camera, Lambertian
    f_color = vec4(to_srgb(albedo * max(dot(nw, V), 0.0)), 1.0);
#else
    float nk = max(dot(nw, u_key_dir), 0.0);
    vec3 color = albedo * (u_ambient + u_key_color * nk + u_fill_color * max(dot(nw, u_fill_dir), 0.0));
#if VIEW == 0
    vec3 H = normalize(u_key_dir + V);
    // Blinn-Phong with exponent 32 by five squarings (a pow costs a log and an exp per pixel)
    float sp = max(dot(nw, H), 0.0);
    sp *= sp; sp *= sp; sp *= sp; sp *= sp; sp *= sp;
    color += u_key_color * (u_specular * sp * step(0.0, nk));
#endif
    f_color = vec4(to_srgb(color), 1.0);
#endif
#endif
#endif
}

#endif
