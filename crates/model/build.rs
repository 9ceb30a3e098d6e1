//! Link flags that libtorch's CUDA build needs. With the linker's default `--as-needed`,
//! nothing references `libtorch_cuda.so` directly, so it is dropped and
//! `tch::Cuda::is_available()` is false on a GPU machine (tch-rs issues #907, #980).
//! For this package's own tests/benches/examples: `--no-as-needed -ltorch` plus an rpath.
//! Link args do not reach other packages' binaries (the CLI), so `src/cuda.rs` also
//! dlopens `libtorch_cuda.so` at run time; its default path is passed in here.
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_TCH_LIBTORCH_LIB");
    let Some(lib) = std::env::var_os("DEP_TCH_LIBTORCH_LIB").map(PathBuf::from) else {
        println!("cargo:rustc-env=PRIBOOT_LIBTORCH_LIB=");
        return; // torch-sys exports it on Linux and macOS only
    };
    println!("cargo:rustc-env=PRIBOOT_LIBTORCH_LIB={}", lib.display());
    println!("cargo:rustc-link-arg=-Wl,--no-as-needed");
    println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib.display());
    println!("cargo:rustc-link-arg=-ltorch");
}
