//! Offscreen render targets and readback.

use crate::device::Gpu;
use crate::error::WgpuError;

/// Colour format of offscreen targets: UNORM, no sRGB conversion.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// An `Rgba8Unorm` colour texture and a `Depth32Float` depth texture.
#[derive(Debug)]
pub struct OffscreenTarget {
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    width: u32,
    height: u32,
}

/// A depth texture of a size.
pub(crate) fn depth_view(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("farol depth"),
            size: wgpu::Extent3d {
                width: width.max(1),
                height: height.max(1),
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

impl OffscreenTarget {
    /// A `width × height` target (each at least 1).
    pub fn new(gpu: &Gpu, width: u32, height: u32) -> Self {
        let (width, height) = (width.max(1), height.max(1));
        let color = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("farol colour"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        Self {
            color_view: color.create_view(&Default::default()),
            color,
            depth_view: depth_view(&gpu.device, width, height),
            width,
            height,
        }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The colour and depth views, for [`crate::renderer::WgpuRenderer::submit`].
    pub fn views(&self) -> (&wgpu::TextureView, &wgpu::TextureView) {
        (&self.color_view, &self.depth_view)
    }

    /// Reads the colour back, top row first.
    pub fn read(&self, gpu: &Gpu) -> Result<image::RgbaImage, WgpuError> {
        read_texture(gpu, &self.color, self.width, self.height)
    }
}

/// The `width × height` top-left pixels of an 8-bit, four-channel texture
/// (one with `COPY_SRC`), as its bytes, top row first: copied into a buffer
/// with rows padded to 256 bytes, mapped, and the padding stripped.
pub fn read_texture(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage, WgpuError> {
    let row = 4 * width;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("farol readback"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| WgpuError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| WgpuError::Readback(e.to_string()))?
        .map_err(|e| WgpuError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity((row * height) as usize);
    {
        let view = buffer
            .get_mapped_range(..)
            .map_err(|e| WgpuError::Readback(e.to_string()))?;
        for r in 0..height as usize {
            let start = r * padded as usize;
            pixels.extend_from_slice(&view[start..start + row as usize]);
        }
    }
    buffer.unmap();
    gpu.check()?;
    image::RgbaImage::from_raw(width, height, pixels)
        .ok_or_else(|| WgpuError::Readback("short buffer".into()))
}
