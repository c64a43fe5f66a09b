//! Compiles the C++ side of the cxx bridge into the library, so that a host
//! links one archive (or loads one shared object) and nothing else of ours.

fn main() {
    cxx_build::bridge("src/bridge.rs")
        .std("c++17")
        .compile("shrec-ffi-cxx");
    println!("cargo:rerun-if-changed=src/bridge.rs");
    println!("cargo:rerun-if-changed=include/shrec/progress.h");
}
