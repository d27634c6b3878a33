//! The live preview (`render --preview-every SECONDS`): the PNG output is
//! rewritten while the render runs, at most every SECONDS, after a chunk
//! of samples (path tracer, `progressive::render_progressive`) or a pass
//! (photon mapper), written beside it and renamed over it
//! (`image_io::write_png_atomic`) so that a viewer never reads half a file.

use std::path::PathBuf;
use std::time::Instant;

use crate::film::{Accum, Film};
use crate::tonemap::ToneMap;

pub struct Preview {
    path: PathBuf,
    every: f64,
    last: Instant,
    tone: ToneMap,
    /// The chunks so far (path tracer).
    acc: Option<Accum>,
    /// Previews written.
    pub written: u32,
    failed: bool,
}

impl Preview {
    pub fn new(path: PathBuf, every: f64, tone: ToneMap) -> Self {
        Self { path, every, last: Instant::now(), tone, acc: None, written: 0, failed: false }
    }

    /// Adds a chunk of a progressive render; rewrites the PNG when due.
    pub fn add_chunk(&mut self, part: &Accum) {
        match &mut self.acc {
            Some(a) => a.merge(part),
            None => self.acc = Some(part.clone()),
        }
        if self.due() {
            let film = self.acc.as_ref().expect("just set").to_film();
            self.write(&film);
        }
    }

    /// The image after a photon pass; rewrites the PNG when due.
    pub fn add_film(&mut self, film: &Film) {
        if self.due() {
            self.write(film);
        }
    }

    fn due(&self) -> bool {
        !self.failed && self.last.elapsed().as_secs_f64() >= self.every
    }

    fn write(&mut self, film: &Film) {
        match crate::image_io::write_png_atomic(&self.path, film.width, film.height, &film.mean(), &self.tone) {
            Ok(()) => self.written += 1,
            Err(e) => {
                // The render goes on; its outputs are written at the end.
                eprintln!("warning: no more previews: {e}");
                self.failed = true;
            }
        }
        self.last = Instant::now();
    }
}

/// A photon render's stop rule with the preview after each pass.
pub struct PreviewHook<'a, H: crate::cpu::photon::PassHook> {
    pub inner: &'a mut H,
    pub preview: &'a mut Preview,
}

impl<H: crate::cpu::photon::PassHook> crate::cpu::photon::PassHook for PreviewHook<'_, H> {
    fn needs_film(&self) -> bool {
        true
    }

    fn before_passes(&mut self) {
        self.inner.before_passes();
    }

    fn after_pass(&mut self, passes: u32, film: Option<&Film>) -> bool {
        if let Some(f) = film {
            self.preview.add_film(f);
        }
        self.inner.after_pass(passes, film)
    }
}
