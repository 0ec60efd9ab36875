//! An offscreen render target owned by the renderer's caller: an RGBA8 sRGB texture the frame
//! is resolved (or upscaled) into and a readback buffer, for still images, video frames and
//! tests. Also the one image comparison used by the golden tests.
//!
//! Main items: [`OffscreenTarget`] and [`image_difference`] / [`ImageDifference`].
//!
//! ```
//! use talking_head::render::image_difference;
//! let a = image::RgbaImage::from_pixel(4, 4, image::Rgba([10, 20, 30, 255]));
//! let mut b = a.clone();
//! b.put_pixel(0, 0, image::Rgba([200, 20, 30, 255]));
//! let d = image_difference(&a, &b, 8).unwrap();
//! assert_eq!(d.differing_fraction, 1.0 / 16.0);
//! ```

use super::RenderError;

/// Where an offscreen frame is drawn and read back from.
#[derive(Debug)]
pub struct OffscreenTarget {
    width: u32,
    height: u32,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
    /// The submission that last copied a frame into `readback`.
    submission: Option<wgpu::SubmissionIndex>,
}

impl OffscreenTarget {
    /// The texture's format.
    pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

    /// A target of `width`×`height` pixels.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Result<Self, RenderError> {
        Self::with_format(device, width, height, Self::FORMAT)
    }

    /// A target of `width`×`height` pixels in `format`: `Rgba8UnormSrgb` (as
    /// [`OffscreenTarget::new`]) or `Rgba8Unorm` (what a window's surface often is).
    pub fn with_format(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        if !matches!(
            format,
            wgpu::TextureFormat::Rgba8UnormSrgb | wgpu::TextureFormat::Rgba8Unorm
        ) {
            return Err(RenderError::BadArgument(format!(
                "an offscreen target cannot be {format:?} (RGBA8 only)"
            )));
        }
        let max = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadArgument(format!(
                "image size {width}x{height} is out of range (1 to {max} pixels a side)"
            )));
        }
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(OffscreenTarget {
            width,
            height,
            view: texture.create_view(&Default::default()),
            texture,
            readback,
            padded_row,
            submission: None,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The texture's format.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.texture.format()
    }

    /// The texture's view, to draw into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Copies what the texture holds now (after all work submitted so far) into the readback
    /// buffer, waits and returns it (RGBA8, bytes as stored).
    pub fn read_now(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<image::RgbaImage, RenderError> {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("offscreen read"),
        });
        self.copy_to_readback(&mut encoder);
        let index = queue.submit([encoder.finish()]);
        self.submitted(index);
        self.read(device)
    }

    /// Records the copy of the image into the readback buffer.
    pub(crate) fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Notes the submission that holds the copy.
    pub(crate) fn submitted(&mut self, index: wgpu::SubmissionIndex) {
        self.submission = Some(index);
    }

    /// Waits for the last frame submitted into this target (not for later work submitted
    /// elsewhere) and returns its image (RGBA8, sRGB-encoded).
    pub fn read(&mut self, device: &wgpu::Device) -> Result<image::RgbaImage, RenderError> {
        let mut pixels = Vec::with_capacity((self.width * self.height * 4) as usize);
        self.read_into(device, &mut pixels)?;
        image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| RenderError::Readback("the image has the wrong size".into()))
    }

    /// Like [`OffscreenTarget::read`], into `pixels` (cleared first; tightly packed RGBA8
    /// rows), so a caller can reuse its buffers.
    pub fn read_into(
        &mut self,
        device: &wgpu::Device,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        let Some(index) = self.submission.take() else {
            return Err(RenderError::Readback(
                "no frame was rendered into this target".into(),
            ));
        };
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        match rx.try_recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(RenderError::Readback(e.to_string())),
            Err(_) => {
                // The mapping is done once its submission is; let the device report it.
                device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .map_err(|e| RenderError::Readback(e.to_string()))?;
                match rx.recv() {
                    Ok(Ok(())) => {}
                    Ok(Err(e)) => return Err(RenderError::Readback(e.to_string())),
                    Err(_) => {
                        return Err(RenderError::Readback("the map callback never ran".into()))
                    }
                }
            }
        }
        pixels.clear();
        pixels.reserve((self.width * self.height * 4) as usize);
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in view.chunks_exact(self.padded_row as usize) {
                pixels.extend_from_slice(&row[..(self.width * 4) as usize]);
            }
        }
        self.readback.unmap();
        Ok(())
    }
}

/// How two images of the same size differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageDifference {
    /// Mean absolute difference over all RGB channels, in 8-bit steps.
    pub mean_abs: f64,
    /// Fraction of pixels where some channel differs by more than the threshold.
    pub differing_fraction: f64,
    /// Largest channel difference.
    pub max_abs: u8,
}

impl ImageDifference {
    /// Whether the difference is within both limits.
    pub fn within(&self, max_mean_abs: f64, max_differing_fraction: f64) -> bool {
        self.mean_abs <= max_mean_abs && self.differing_fraction <= max_differing_fraction
    }
}

/// Compares two images: the mean absolute difference and the fraction of pixels differing by
/// more than `pixel_threshold` in some channel.
pub fn image_difference(
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    pixel_threshold: u8,
) -> Result<ImageDifference, RenderError> {
    if a.dimensions() != b.dimensions() {
        return Err(RenderError::Image(format!(
            "images of different sizes: {}x{} and {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        )));
    }
    let mut sum = 0u64;
    let mut differing = 0u64;
    let mut max_abs = 0u8;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let mut worst = 0u8;
        for c in 0..3 {
            let d = p.0[c].abs_diff(q.0[c]);
            sum += d as u64;
            worst = worst.max(d);
        }
        max_abs = max_abs.max(worst);
        if worst > pixel_threshold {
            differing += 1;
        }
    }
    let n = (a.width() as u64 * a.height() as u64).max(1);
    Ok(ImageDifference {
        mean_abs: sum as f64 / (n * 3) as f64,
        differing_fraction: differing as f64 / n as f64,
        max_abs,
    })
}
