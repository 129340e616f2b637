//! The point-splat pipeline (`shaders/points.wgsl`) and the GPU buffers of one point cloud.

use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

/// The depth format of every target the splats are drawn into.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// The shader's `View` uniform.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ViewUniform {
    view_proj: [[f32; 4]; 4],
    viewport: [f32; 2],
    point_size: f32,
    _pad: f32,
}

/// One point cloud on the GPU: positions (metres, +Y up) and RGBA colours, one entry per point.
pub struct PointBuffers {
    positions: wgpu::Buffer,
    colors: wgpu::Buffer,
    count: u32,
    /// The smallest corner of the points' bounds.
    pub min: Vec3,
    /// The largest corner of the points' bounds.
    pub max: Vec3,
}

impl PointBuffers {
    /// Uploads `positions` (x y z per point) and `colors` (r g b a bytes per point). Lengths
    /// must agree; non-finite coordinates are left out of the bounds.
    pub fn new(device: &wgpu::Device, positions: &[f32], colors: &[u8]) -> Result<Self, String> {
        if positions.len() % 3 != 0 {
            return Err(format!(
                "{} coordinates do not make whole points",
                positions.len()
            ));
        }
        let count = positions.len() / 3;
        if colors.len() != count * 4 {
            return Err(format!(
                "{count} points but {} colour bytes (expected {})",
                colors.len(),
                count * 4
            ));
        }
        let count = u32::try_from(count).map_err(|_| "too many points".to_string())?;
        let (min, max) = positions
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .filter(|p| p.is_finite())
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p), hi.max(p))
            });
        let buffer = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::VERTEX,
            })
        };
        // Empty buffers are not allowed everywhere: give empty clouds one padding element.
        let pad = [0u8; 16];
        let pos_bytes: &[u8] = bytemuck::cast_slice(positions);
        Ok(PointBuffers {
            positions: buffer(
                "points.positions",
                if count == 0 { &pad } else { pos_bytes },
            ),
            colors: buffer("points.colors", if count == 0 { &pad } else { colors }),
            count,
            min,
            max,
        })
    }

    /// How many points there are.
    pub fn len(&self) -> u32 {
        self.count
    }

    /// True when the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The bounds, or `None` when no point is finite.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        (self.min.cmple(self.max).all()).then_some((self.min, self.max))
    }
}

/// What a draw call needs to know about its target.
#[derive(Clone, Copy, Debug)]
pub struct TargetInfo {
    /// The colour format.
    pub format: wgpu::TextureFormat,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

/// The splat pipeline: shader, uniform, and one render pipeline per colour format in use.
pub struct PointPipeline {
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    pipelines: Vec<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
}

impl PointPipeline {
    /// Compiles the shader and makes the uniform and its bind group.
    pub fn new(device: &wgpu::Device) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("points.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/points.wgsl").into()),
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("points.view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<ViewUniform>() as u64
                    ),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("points"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("points.view"),
            size: std::mem::size_of::<ViewUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("points.view"),
            layout: &bind_group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        PointPipeline {
            shader,
            layout,
            uniform,
            bind_group,
            pipelines: Vec::new(),
        }
    }

    /// Records a pass that clears `color`/`depth` to `background` and draws every cloud of
    /// `clouds` (in one depth buffer) as splats of `point_size` pixels seen through
    /// `view_proj`. The uniform is written through `queue`, so submit before recording the next
    /// draw.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        target: TargetInfo,
        background: wgpu::Color,
        clouds: &[&PointBuffers],
        view_proj: Mat4,
        point_size: f32,
    ) {
        let (w, h) = target.size;
        let uniform = ViewUniform {
            view_proj: view_proj.to_cols_array_2d(),
            viewport: [w as f32, h as f32],
            point_size,
            _pad: 0.0,
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        let pipeline = self.pipeline(device, target.format).clone();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("points"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(background),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        for points in clouds.iter().filter(|p| !p.is_empty()) {
            pass.set_vertex_buffer(0, points.positions.slice(..));
            pass.set_vertex_buffer(1, points.colors.slice(..));
            pass.draw(0..4, 0..points.count);
        }
    }

    /// The render pipeline for a colour format, made on first use.
    fn pipeline(
        &mut self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> &wgpu::RenderPipeline {
        if let Some(i) = self.pipelines.iter().position(|(f, _)| *f == format) {
            return &self.pipelines[i].1;
        }
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: 4,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![1 => Unorm8x4],
            }),
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("points"),
            layout: Some(&self.layout),
            vertex: wgpu::VertexState {
                module: &self.shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &self.shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.push((format, pipeline));
        &self.pipelines[self.pipelines.len() - 1].1
    }
}

/// A depth texture view of the given size.
pub fn depth_view(device: &wgpu::Device, (w, h): (u32, u32)) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d {
                width: w.max(1),
                height: h.max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&Default::default())
}
