//! Reading buffers back to the host, with a timeout on every wait.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use super::context::SUBMIT_TIMEOUT;

use super::{GpuContext, GpuError};

/// Copies `buffer[..bytes]` to the host.
pub fn read_buffer(ctx: &GpuContext, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: bytes.max(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    enc.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes);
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
