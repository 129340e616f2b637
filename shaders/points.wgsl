// Point splats: every scan point is an instanced screen-space quad (a 4-vertex strip) of a fixed
// size in pixels, cut to a disc in the fragment stage and shaded like a tiny sphere so depth
// reads. WebGL2 cannot size points, hence quads; the depth test keeps the nearest splat.

struct View {
    // Projection times view: world (metres, +Y up) to clip space.
    view_proj: mat4x4<f32>,
    // Render target size in pixels.
    viewport: vec2<f32>,
    // Splat diameter in pixels.
    point_size: f32,
    _pad: f32,
};

@group(0) @binding(0) var<uniform> view: View;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // Position inside the splat: -1..1 on both axes.
    @location(0) corner: vec2<f32>,
    @location(1) color: vec4<f32>,
};

// The four corners of a quad, in triangle-strip order.
fn quad_corner(index: u32) -> vec2<f32> {
    let x = f32(index & 1u) * 2.0 - 1.0;
    let y = f32((index >> 1u) & 1u) * 2.0 - 1.0;
    return vec2<f32>(x, y);
}

@vertex
fn vs_main(
    @builtin(vertex_index) vertex: u32,
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
) -> VertexOut {
    let corner = quad_corner(vertex);
    let centre = view.view_proj * vec4<f32>(position, 1.0);
    // Half the splat size, in normalised device units, scaled by w to stay fixed on screen.
    let half = corner * view.point_size / view.viewport * centre.w;
    var out: VertexOut;
    out.clip = vec4<f32>(centre.xy + half, centre.zw);
    out.corner = corner;
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let r2 = dot(in.corner, in.corner);
    if r2 > 1.0 {
        discard;
    }
    // Lambert-like falloff towards the rim of the disc.
    let shade = 0.7 + 0.3 * sqrt(1.0 - r2);
    return vec4<f32>(in.color.rgb * shade, 1.0);
}
