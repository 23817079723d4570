//! Every `shaders/*.wgsl` parsed and validated by naga (no GPU needed) as the device gets it
//! (a kernel after `gls_common.wgsl`, the shared declarations; that file alone), its header
//! checked, its binding interface compared with a snapshot in `tests/snapshots/` (a change to it
//! must be deliberate: rewrite the snapshots with `UPDATE_SNAPSHOTS=1 cargo test -p gls-gpu --test
//! shaders` and review the diff), and the sizes of the host's Pod structs held to naga's layout.

use gls_gpu::kernels::{COMMON_WGSL, KERNELS};
use gls_gpu::layout::STRUCT_SIZES;
use naga::proc::Layouter;
use naga::valid::{Capabilities, ValidationFlags, Validator};
use naga::{AddressSpace, Module, StorageAccess, TypeInner};
use std::path::{Path, PathBuf};

fn shaders_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders")
}

fn wgsl_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(shaders_dir())
        .expect("shaders/")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    v.sort();
    v
}

const COMMON: &str = "gls_common.wgsl";

/// The source the device gets for a file: a kernel after the shared declarations.
fn device_source(path: &Path) -> String {
    let own = std::fs::read_to_string(path).unwrap();
    if path.file_name().is_some_and(|n| n == COMMON) {
        own
    } else {
        format!("{COMMON_WGSL}{own}")
    }
}

fn parse_and_validate(path: &Path) -> Module {
    let src = device_source(path);
    let module = naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
    // Capabilities::empty(): only what every WebGPU device has.
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: validation: {}", path.display(), e.emit_to_string(&src)));
    module
}

fn type_name(module: &Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    if let Some(n) = &t.name {
        return n.clone();
    }
    match &t.inner {
        TypeInner::Scalar(s) => scalar(s),
        TypeInner::Vector { size, scalar: s } => format!("vec{}<{}>", *size as u8, scalar(s)),
        TypeInner::Array { base, size, .. } => match size {
            naga::ArraySize::Constant(n) => format!("array<{}, {}>", type_name(module, *base), n),
            _ => format!("array<{}>", type_name(module, *base)),
        },
        other => format!("{other:?}"),
    }
}

fn scalar(s: &naga::Scalar) -> String {
    let k = match s.kind {
        naga::ScalarKind::Float => "f",
        naga::ScalarKind::Uint => "u",
        naga::ScalarKind::Sint => "i",
        naga::ScalarKind::Bool => return "bool".into(),
        _ => "?",
    };
    format!("{k}{}", s.width * 8)
}

/// The binding interface: entry points and workgroup sizes, overrides, every bound global with
/// its address space and type, and the layout (offset, size) of every struct.
fn interface(name: &str, module: &Module) -> String {
    let mut layouter = Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let mut out = format!("# binding interface of shaders/{name} (rewrite: UPDATE_SNAPSHOTS=1 cargo test -p gls-gpu --test shaders)\n");
    for ep in &module.entry_points {
        let overridden =
            ep.workgroup_size_overrides.as_ref().is_some_and(|o| o.iter().any(|x| x.is_some()));
        out += &format!(
            "entry {} {:?} workgroup_size {:?}{}\n",
            ep.name,
            ep.stage,
            ep.workgroup_size,
            if overridden { " (x from an override)" } else { "" }
        );
    }
    for (_, o) in module.overrides.iter() {
        out += &format!(
            "override {}: {}\n",
            o.name.as_deref().unwrap_or("?"),
            type_name(module, o.ty)
        );
    }
    let mut globals: Vec<_> = module
        .global_variables
        .iter()
        .filter_map(|(_, g)| g.binding.as_ref().map(|b| (b.group, b.binding, g)))
        .collect();
    globals.sort_by_key(|g| (g.0, g.1));
    for (group, binding, g) in globals {
        let space = match g.space {
            AddressSpace::Uniform => "uniform".to_string(),
            AddressSpace::Storage { access } => {
                if access.contains(StorageAccess::STORE) {
                    "storage, read_write".into()
                } else {
                    "storage, read".into()
                }
            }
            other => format!("{other:?}"),
        };
        out += &format!(
            "@group({group}) @binding({binding}) {space} {}: {} ({} bytes)\n",
            g.name.as_deref().unwrap_or("?"),
            type_name(module, g.ty),
            layouter[g.ty].size
        );
    }
    for (h, t) in module.types.iter() {
        if let TypeInner::Struct { members, span } = &t.inner {
            let fields: Vec<String> = members
                .iter()
                .map(|m| {
                    format!(
                        "{}@{}: {}",
                        m.name.as_deref().unwrap_or("?"),
                        m.offset,
                        type_name(module, m.ty)
                    )
                })
                .collect();
            out += &format!(
                "struct {} ({} bytes, align {}): {}\n",
                t.name.as_deref().unwrap_or("?"),
                span,
                layouter[h].alignment.round_up(1),
                fields.join(", ")
            );
        }
    }
    out
}

#[test]
fn every_wgsl_file_parses_validates_and_opens_with_its_header() {
    let files = wgsl_files();
    assert!(files.len() >= 2, "shaders/ holds the GLS kernels");
    for path in &files {
        let src = std::fs::read_to_string(path).unwrap();
        parse_and_validate(path);
        let header: String =
            src.lines().take_while(|l| l.starts_with("//")).collect::<Vec<_>>().join("\n");
        for word in ["Purpose", "Bindings", "Workgroup size"] {
            assert!(
                header.contains(word),
                "{}: the opening comment must state its {word}",
                path.display()
            );
        }
    }
}

#[test]
fn the_host_embeds_every_kernel_file() {
    for path in wgsl_files() {
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if name == COMMON {
            assert_eq!(COMMON_WGSL, std::fs::read_to_string(&path).unwrap(), "{name}");
            continue;
        }
        let (_, src, _) = KERNELS
            .iter()
            .find(|k| k.0 == name)
            .unwrap_or_else(|| panic!("{name} has no host struct in kernels.rs"));
        assert_eq!(*src, device_source(&path), "{name}");
    }
}

#[test]
fn binding_interfaces_match_their_snapshots() {
    let update = std::env::var_os("UPDATE_SNAPSHOTS").is_some();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    for path in wgsl_files() {
        let name = path.file_name().unwrap().to_str().unwrap();
        let got = interface(name, &parse_and_validate(&path));
        let snap = dir.join(format!("{}.interface.txt", name.trim_end_matches(".wgsl")));
        if update {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&snap, &got).unwrap();
            eprintln!("rewrote {}", snap.display());
            continue;
        }
        let want = std::fs::read_to_string(&snap).unwrap_or_else(|_| {
            panic!(
                "{} missing: run UPDATE_SNAPSHOTS=1 cargo test -p gls-gpu --test shaders",
                snap.display()
            )
        });
        assert_eq!(got, want, "{name}: binding interface changed; if deliberate, rewrite the snapshot (UPDATE_SNAPSHOTS=1) and review the diff");
    }
}

#[test]
fn pod_structs_have_the_wgsl_sizes_and_kernels_fit_small_devices() {
    for path in wgsl_files() {
        let module = parse_and_validate(&path);
        let mut layouter = Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        let mut storage = 0;
        for (_, g) in module.global_variables.iter() {
            if matches!(g.space, AddressSpace::Storage { .. }) {
                storage += 1;
            }
        }
        // SwiftShader's WebGPU: 10 storage buffers per stage, 256 invocations per workgroup.
        assert!(storage <= 10, "{}: {storage} storage buffers", path.display());
        for ep in &module.entry_points {
            assert!(
                ep.workgroup_size.iter().product::<u32>() <= 256,
                "{}: workgroup {:?}",
                path.display(),
                ep.workgroup_size
            );
        }
        for (h, t) in module.types.iter() {
            let Some(name) = &t.name else { continue };
            if let Some((_, size)) = STRUCT_SIZES.iter().find(|s| s.0 == name) {
                assert_eq!(layouter[h].size as usize, *size, "{}: struct {name}", path.display());
            }
        }
    }
}

/// The status codes of the kernels are gls-core's one encoding (`FitStatus::code`, the wasm
/// rows' 0 = stable), plus the host's truncation flag.
#[test]
fn wgsl_status_codes_are_the_core_encoding() {
    use gls_core::fit::FitStatus;
    use gls_gpu::layout::{STATUS_STABLE, STATUS_TRUNCATED, STATUS_UNDEFINED, STATUS_UNSTABLE};
    let src = std::fs::read_to_string(shaders_dir().join(COMMON)).unwrap();
    let value = |name: &str| -> u32 {
        let line = src
            .lines()
            .find(|l| l.starts_with(&format!("const {name}: u32 = ")))
            .unwrap_or_else(|| panic!("{COMMON} declares no {name}"));
        line.rsplit("= ")
            .next()
            .unwrap()
            .trim_end_matches(';')
            .trim_end_matches('u')
            .parse()
            .unwrap()
    };
    for (name, status) in [
        ("STATUS_STABLE", FitStatus::Stable),
        ("STATUS_UNSTABLE", FitStatus::Unstable),
        ("STATUS_UNDEFINED", FitStatus::Undefined),
    ] {
        assert_eq!(value(name), status.code(), "{name}");
    }
    assert_eq!((STATUS_STABLE, STATUS_UNSTABLE, STATUS_UNDEFINED), (0, 1, 2));
    assert_eq!(value("STATUS_TRUNCATED"), STATUS_TRUNCATED);
    assert!(FitStatus::from_code(STATUS_TRUNCATED).is_none());
}
