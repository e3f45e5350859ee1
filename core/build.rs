//! Links the system OpenBLAS when the `lmi` feature (clarabel with PSD cones) is on
//! (docs/design.md §8): clarabel's `sdp-openblas` would download OpenBLAS and fails offline.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_LMI").is_some() {
        println!("cargo:rustc-link-lib=dylib=openblas");
    }
}
