//! Errors of the GPU backend. None of them is a panic or a hang: every wait
//! on the device has a timeout, and device loss and validation errors are
//! caught and reported.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found. For a software Vulkan device install lavapipe (Debian/Ubuntu: `apt-get install mesa-vulkan-drivers`), or use --backend cpu"
    )]
    NoAdapter,
    #[error("no GPU adapter matches `{filter}`; adapters found: {found}")]
    NoMatch { filter: String, found: String },
    #[error("cannot open the GPU device: {0}")]
    Device(String),
    #[error("the scene's {what} need {size} bytes, more than this device's storage-binding limit of {limit} bytes ({adapter})")]
    TooLarge { what: &'static str, size: u64, limit: u64, adapter: String },
    #[error("the scene's {what} need {size} bytes, more than {chunks} bindings of this device's storage-binding limit of {limit} bytes hold ({adapter})")]
    TooLargeSplit { what: &'static str, size: u64, chunks: u32, limit: u64, adapter: String },
    #[error(
        "one photon pass needs {size} bytes of {what}, more than this device's storage-binding limit of {limit} bytes ({adapter}); lower [photons] count (or --photons) and raise passes"
    )]
    PhotonsTooLarge { what: &'static str, size: u64, limit: u64, adapter: String },
    #[error("GPU validation error: {0}")]
    Validation(String),
    #[error("the GPU device was lost: {0}")]
    Lost(String),
    #[error("the GPU did not finish {what} within {seconds} s")]
    Timeout { what: String, seconds: u64 },
    #[error("shader composition failed: {0}")]
    Compose(String),
}
