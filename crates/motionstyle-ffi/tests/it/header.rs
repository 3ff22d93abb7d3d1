//! `include/motionstyle.h` against the code: every `extern "C"` function of `src/` is declared in the header
//! with the same name, return type and parameter types, the header declares nothing else, and its `MS_*` codes
//! have the library's values. The parsing is deliberately simple: the header is hand-written in one style.

use std::collections::BTreeMap;
use std::path::Path;

/// name → (return type, parameter types), each type normalised to C spelling without blanks (`const char*`).
type Signatures = BTreeMap<String, (String, Vec<String>)>;

/// A Rust FFI type in C spelling: `*const c_char` → `const char*`, `*mut MsModel` → `MsModel*`.
fn c_type_of_rust(t: &str) -> String {
    let t = t.trim();
    if let Some(rest) = t.strip_prefix("*const ") {
        return format!("const {}*", c_type_of_rust(rest));
    }
    if let Some(rest) = t.strip_prefix("*mut ") {
        return format!("{}*", c_type_of_rust(rest));
    }
    let base = t.rsplit("::").next().unwrap_or(t);
    match base {
        "c_char" => "char",
        "c_int" | "i32" => "int",
        "usize" => "size_t",
        "f64" => "double",
        "()" | "" => "void",
        other => other,
    }
    .to_owned()
}

/// A C type with its blanks normalised: none around `*`, single blanks elsewhere.
fn normalise_c(t: &str) -> String {
    let t = t.split_whitespace().collect::<Vec<_>>().join(" ");
    t.replace(" *", "*").replace("* ", "*")
}

fn rust_signatures(src: &Path) -> Signatures {
    let mut out = Signatures::new();
    let mut files: Vec<_> = std::fs::read_dir(src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        // Code only: comments and docs may mention extern "C" in prose.
        let code: String = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for (at, _) in code.match_indices("extern \"C\" fn ") {
            let rest = &code[at + "extern \"C\" fn ".len()..];
            let open = rest.find('(').unwrap();
            let name = rest[..open].trim().to_owned();
            let close = rest.find(')').unwrap();
            let params = rest[open + 1..close]
                .split(',')
                .filter(|p| !p.trim().is_empty())
                .map(|p| {
                    let (_, ty) = p.split_once(':').unwrap();
                    c_type_of_rust(ty)
                })
                .collect();
            let body = rest.find('{').unwrap();
            let ret = rest[close + 1..body]
                .trim()
                .strip_prefix("->")
                .map_or("void".to_owned(), c_type_of_rust);
            assert!(
                out.insert(name.clone(), (ret, params)).is_none(),
                "{name} twice"
            );
        }
    }
    out
}

/// The header without its comments.
fn header_code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        let end = rest[start..].find("*/").unwrap();
        rest = &rest[start + end + 2..];
    }
    out.push_str(rest);
    out
}

fn header_signatures(code: &str) -> Signatures {
    let mut out = Signatures::new();
    // Declarations are the `;`-terminated statements with a parenthesis, outside preprocessor lines.
    let statements: String = code
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect::<Vec<_>>()
        .join(" ");
    for stmt in statements.split(';') {
        let stmt = stmt.replace("extern \"C\" {", "").replace('}', "");
        let Some(open) = stmt.find('(') else { continue };
        let head = stmt[..open].trim();
        let name_at = head
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
            .map_or(0, |i| i + 1);
        let (ret, name) = head.split_at(name_at);
        let close = stmt.rfind(')').unwrap();
        let params: Vec<String> = stmt[open + 1..close]
            .split(',')
            .map(str::trim)
            .filter(|p| *p != "void" && !p.is_empty())
            .map(|p| {
                // Drop the parameter's name: the identifier at the end.
                let cut = p
                    .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .unwrap();
                normalise_c(&p[..=cut])
            })
            .collect();
        assert!(
            out.insert(name.to_owned(), (normalise_c(ret), params))
                .is_none(),
            "{name} declared twice"
        );
    }
    out
}

fn header_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("include/motionstyle.h"))
        .unwrap()
}

#[test]
fn every_extern_function_is_declared_with_its_signature() {
    let rust = rust_signatures(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let header = header_signatures(&header_code(&header_text()));
    // The functions issue 17 names.
    for name in [
        "ms_last_error",
        "ms_model_load",
        "ms_model_free",
        "ms_model_channels",
        "ms_clip_load",
        "ms_clip_frames",
        "ms_clip_channels",
        "ms_clip_frame",
        "ms_clip_free",
        "ms_translate_bvh",
        "ms_stream_new",
        "ms_stream_push",
        "ms_stream_pull",
        "ms_stream_set_style",
        "ms_stream_free",
        "ms_stream_finish",
        "ms_stream_set_frame_time",
        "ms_stream_set_latency",
        "ms_stream_latency_frames",
        "ms_stream_playback_rate",
    ] {
        assert!(rust.contains_key(name), "{name} is not in src/");
    }
    assert_eq!(rust.len(), 22, "{:?}", rust.keys());
    assert_eq!(header, rust);
    assert_eq!(
        header["ms_translate_bvh"],
        (
            "int".to_owned(),
            vec![
                "const MsModel*".to_owned(),
                "const char*".to_owned(),
                "const char*".to_owned(),
                "double".to_owned(),
                "const char*".to_owned()
            ]
        )
    );
    assert_eq!(header["ms_last_error"], ("const char*".to_owned(), vec![]));
    assert_eq!(
        header["ms_stream_pull"],
        (
            "int".to_owned(),
            vec![
                "MsStream*".to_owned(),
                "double*".to_owned(),
                "size_t".to_owned()
            ]
        )
    );
}

#[test]
fn constants_have_the_library_values() {
    let code = header_code(&header_text());
    let defines: BTreeMap<&str, i32> = code
        .lines()
        .filter_map(|l| l.trim().strip_prefix("#define MS_"))
        .filter_map(|l| {
            let (name, value) = l.split_once(' ')?;
            let v = value.trim().trim_start_matches('(').trim_end_matches(')');
            Some((name, v.parse().ok()?))
        })
        .collect();
    use motionstyle_ffi::*;
    let library = BTreeMap::from([
        ("OK", MS_OK),
        ("ERR_NULL", MS_ERR_NULL),
        ("ERR_UTF8", MS_ERR_UTF8),
        ("ERR_ARGUMENT", MS_ERR_ARGUMENT),
        ("ERR_UNKNOWN_STYLE", MS_ERR_UNKNOWN_STYLE),
        ("ERR_FILE", MS_ERR_FILE),
        ("ERR_MODEL", MS_ERR_MODEL),
        ("ERR_SKELETON", MS_ERR_SKELETON),
        ("ERR_FAILED", MS_ERR_FAILED),
        ("ERR_PANIC", MS_ERR_PANIC),
        ("LATENCY_ONE_CYCLE", MS_LATENCY_ONE_CYCLE),
        ("LATENCY_CYCLE_CLOSED", MS_LATENCY_CYCLE_CLOSED),
    ]);
    assert_eq!(defines, library);
}

#[test]
fn the_parsers_read_what_they_should() {
    assert_eq!(c_type_of_rust("*const crate::MsModel"), "const MsModel*");
    assert_eq!(c_type_of_rust("*mut MsClip"), "MsClip*");
    assert_eq!(normalise_c("const  char *"), "const char*");
    let h = header_signatures("#define X 1\nint f(const char *a, double b);\nvoid g(void);");
    assert_eq!(
        h["f"],
        ("int".into(), vec!["const char*".into(), "double".into()])
    );
    assert_eq!(h["g"], ("void".into(), vec![]));
}
