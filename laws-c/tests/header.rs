//! include/smc_laws.h is what cbindgen makes of this crate: the committed header firmware
//! includes cannot drift from the library. `SMC_UPDATE_HEADER=1 cargo test -p smc-laws-c`
//! writes it.

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut text = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut text);
    let text = String::from_utf8(text).unwrap();
    let path = dir.join("include/smc_laws.h");
    if std::env::var_os("SMC_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == text,
        "include/smc_laws.h is out of date: SMC_UPDATE_HEADER=1 cargo test -p smc-laws-c --test header"
    );
}
