//! Making libtorch's CUDA backend visible from any binary. Its kernels live in
//! `libtorch_cuda.so`, which registers itself when loaded; `--as-needed` linking drops it
//! (nothing references it by symbol), so we dlopen it once before asking for a GPU.
use std::ffi::CString;
use std::sync::OnceLock;

/// Loads `libtorch_cuda.so` if present: first next to the libtorch this crate was built
/// against, then by name (LD_LIBRARY_PATH / rpath, e.g. the GPU image's own torch).
/// Returns whether it is loaded. Harmless on CPU-only libtorch.
pub fn load_cuda_backend() -> bool {
    static LOADED: OnceLock<bool> = OnceLock::new();
    *LOADED.get_or_init(|| {
        let built = env!("PRIBOOT_LIBTORCH_LIB");
        let mut candidates = Vec::new();
        if let Ok(dir) = std::env::var("PRIBOOT_LIBTORCH_LIB") {
            candidates.push(format!("{dir}/libtorch_cuda.so"));
        }
        candidates.push("libtorch_cuda.so".to_string());
        if !built.is_empty() {
            candidates.push(format!("{built}/libtorch_cuda.so"));
        }
        candidates.iter().any(|c| {
            let Ok(name) = CString::new(c.as_str()) else {
                return false;
            };
            // SAFETY: dlopen with a valid C string; the handle is kept open for the process.
            let h = unsafe { libc::dlopen(name.as_ptr(), libc::RTLD_NOW | libc::RTLD_GLOBAL) };
            !h.is_null()
        })
    })
}

/// Whether libtorch sees a CUDA device (after loading the CUDA backend).
pub fn cuda_available() -> bool {
    load_cuda_backend();
    tch::Cuda::is_available()
}
