// The surface editor's 3-D scene: a two-sided lit mesh and line lists drawn
// offscreen (colour + depth), then a full-screen triangle that copies the
// result into egui's render pass. WebGL2-safe: one uniform buffer, no
// storage buffers, no compute.

struct Uniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    key_dir: vec4<f32>,
    fill_dir: vec4<f32>,
    front_color: vec4<f32>,
    back_color: vec4<f32>,
    // x: depth pulled towards the eye for lines (NDC), y: ambient, z: specular.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_mesh(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> MeshOut {
    var out: MeshOut;
    out.clip = u.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    var base = u.front_color.rgb;
    if (!front) {
        // Back faces: lit from their own side, tinted.
        n = -n;
        base = u.back_color.rgb;
    }
    let v = normalize(u.eye.xyz - in.world);
    let key = max(dot(n, u.key_dir.xyz), 0.0);
    let fill = max(dot(n, u.fill_dir.xyz), 0.0);
    let h = normalize(u.key_dir.xyz + v);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * u.params.z;
    let lit = base * (u.params.y + 0.75 * key + 0.3 * fill) + vec3<f32>(spec);
    // Stored gamma-encoded, as egui expects its framebuffer.
    return vec4<f32>(pow(clamp(lit, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(1.0 / 2.2)), 1.0);
}

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_line(@location(0) position: vec3<f32>, @location(1) color: vec4<f32>) -> LineOut {
    var out: LineOut;
    var clip = u.view_proj * vec4<f32>(position, 1.0);
    // Pull lines slightly towards the eye so that lines on the surface win
    // the depth test (depth bias does not apply to line primitives).
    clip.z = clip.z - u.params.x * clip.w;
    out.clip = clip;
    out.color = color;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return in.color;
}
