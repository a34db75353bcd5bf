//! The checked-in header is the one cbindgen generates from the crate: this test fails when it
//! is stale. `CLAVEL_BLESS=1 cargo test -p clavel-ffi --test header` rewrites it.

use std::path::Path;

#[test]
fn header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let path = dir.join("include").join("clavel.h");
    if std::env::var_os("CLAVEL_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/clavel.h");
        return;
    }
    let checked_in = std::fs::read(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "include/clavel.h is stale: regenerate it with CLAVEL_BLESS=1 cargo test -p clavel-ffi --test header"
    );
}
