//! Reading buffers back to the host, with a timeout on every wait.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use super::context::SUBMIT_TIMEOUT;
use crate::film::Film;

use super::{GpuContext, GpuError};

/// Copies `buffer[..bytes]` to the host.
pub fn read_buffer(ctx: &GpuContext, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
    read_range(ctx, buffer, 0, bytes)
}

/// Copies `buffer[offset .. offset + bytes]` to the host (both multiples of 4).
pub fn read_range(ctx: &GpuContext, buffer: &wgpu::Buffer, offset: u64, bytes: u64) -> Result<Vec<u8>, GpuError> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: bytes.max(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    enc.copy_buffer_to_buffer(buffer, offset, &staging, 0, bytes);
    let sub = ctx.queue.submit([enc.finish()]);
    let (tx, rx) = mpsc::channel();
    staging.slice(..bytes).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait(sub, "reading back a buffer")?;
    // The callback runs inside some poll; with several threads on one device
    // that may be another thread's, a moment after our wait returned.
    let start = Instant::now();
    loop {
        match rx.recv_timeout(Duration::from_millis(5)) {
            Ok(Ok(())) => break,
            Ok(Err(e)) => return Err(GpuError::Lost(format!("buffer mapping failed: {e}"))),
            Err(_) if start.elapsed() > SUBMIT_TIMEOUT => {
                return Err(GpuError::Timeout { what: "mapping a buffer".into(), seconds: SUBMIT_TIMEOUT.as_secs() })
            }
            Err(_) => {
                let _ = ctx.device.poll(wgpu::PollType::Poll);
                ctx.check()?;
            }
        }
    }
    let data = staging.slice(..bytes).get_mapped_range().map_err(|e| GpuError::Lost(format!("{e}")))?.to_vec();
    staging.unmap();
    Ok(data)
}

/// Reads the interleaved film buffer of the path kernels (per pixel: sum
/// rgb + ray count, then sum of squares) into a [`Film`] of `spp` samples;
/// returns it with the total ray count.
pub fn read_film(ctx: &GpuContext, buffer: &wgpu::Buffer, width: u32, height: u32, spp: u32) -> Result<(Film, u64), GpuError> {
    let bytes = read_buffer(ctx, buffer, width as u64 * height as u64 * 32)?;
    Ok(film_from_pairs(bytemuck::cast_slice(&bytes), width, height, spp))
}

/// A film from the kernels' layout: per pixel (sum r, g, b, rays), (sum of
/// squares r, g, b, 0). Also returns the total ray count.
pub fn film_from_pairs(data: &[[f32; 4]], width: u32, height: u32, spp: u32) -> (Film, u64) {
    let pixels = width as usize * height as usize;
    let mut film = Film::new(width, height);
    film.spp = spp;
    let mut rays = 0u64;
    for i in 0..pixels {
        film.sum[i] = data[2 * i];
        film.sum_sq[i] = data[2 * i + 1];
        rays += data[2 * i][3] as u64;
    }
    (film, rays)
}
