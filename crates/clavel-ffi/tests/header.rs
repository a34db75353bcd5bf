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

/// The header compiles as C11 with every warning an error (and as C++ where a compiler is
/// installed): a name used for both a type and a function, say, fails here. Skipped, with a
/// message, when no C compiler is installed.
#[test]
fn header_compiles_as_c11() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let header = dir.join("include").join("clavel.h");
    let out = std::env::temp_dir().join(format!("clavel-header-{}.c", std::process::id()));
    std::fs::write(&out, "#include \"clavel.h\"\nint main(void) { clavel_robot_f64 r; clavel_robot_f32 s; (void)r; (void)s; return 0; }\n").unwrap();
    for (cc, std_flag) in [("cc", "-std=c11"), ("c++", "-std=c++17")] {
        let mut cmd = std::process::Command::new(cc);
        if cc == "c++" {
            cmd.args(["-x", "c++"]);
        }
        let result = cmd
            .args([
                std_flag,
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-fsyntax-only",
                "-I",
            ])
            .arg(header.parent().unwrap())
            .arg(&out)
            .output();
        match result {
            Err(_) => eprintln!("{cc} not found: the header's compile check is skipped"),
            Ok(o) => assert!(
                o.status.success(),
                "{cc} {std_flag} rejects include/clavel.h:\n{}",
                String::from_utf8_lossy(&o.stderr)
            ),
        }
    }
    let _ = std::fs::remove_file(&out);
}

/// Every exported function of the crate is declared in the header (cbindgen does not see
/// functions a macro writes, for one).
#[test]
fn header_declares_every_exported_function() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let header = std::fs::read_to_string(dir.join("include").join("clavel.h")).unwrap();
    let mut count = 0;
    for entry in std::fs::read_dir(dir.join("src")).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        for line in text.lines() {
            let line = line.trim_start();
            let Some(rest) = line
                .strip_prefix("pub unsafe extern \"C\" fn ")
                .or_else(|| line.strip_prefix("pub extern \"C\" fn "))
            else {
                continue;
            };
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let declared =
                header.contains(&format!(" {name}(")) || header.contains(&format!("*{name}("));
            assert!(declared, "{name} is not in include/clavel.h");
            count += 1;
        }
    }
    assert!(count >= 29, "{count} exported functions found");
}
