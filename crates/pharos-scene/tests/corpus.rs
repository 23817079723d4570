//! The shared accept/reject corpus (`tests/scene-docs/cases.json`, see its README), judged by
//! the native implementation. `web/test/scene-doc.test.ts` runs the same cases through wasm.
use serde_json::Value;
use std::path::PathBuf;

fn corpus_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/scene-docs")
}

#[test]
fn every_case_is_judged_as_recorded() {
    let dir = corpus_dir();
    let cases: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cases.json")).unwrap()).unwrap();
    assert!(cases.len() >= 30, "the corpus is there");
    let bless = std::env::var_os("PHAROS_BLESS").is_some();
    let mut failures = Vec::new();
    for case in &cases {
        let name = case["name"].as_str().unwrap();
        let text = match case.get("raw") {
            Some(raw) => raw.as_str().unwrap().to_string(),
            None => serde_json::to_string(&case["doc"]).unwrap(),
        };
        let got = pharos_scene::normalize(&text);
        match (case.get("error").and_then(Value::as_str), got) {
            (Some(want), Err(e)) if e.to_string().contains(want) => {}
            (Some(want), Err(e)) => failures.push(format!(
                "{name}: refused with {e:?}, expected a message containing {want:?}"
            )),
            (Some(want), Ok(_)) => {
                failures.push(format!("{name}: accepted, expected an error containing {want:?}"))
            }
            (None, Err(e)) => failures.push(format!("{name}: refused: {e}")),
            (None, Ok(normal)) => {
                let golden = dir.join("normalized").join(format!("{name}.json"));
                if bless {
                    std::fs::write(&golden, format!("{normal}\n")).unwrap();
                }
                let want = std::fs::read_to_string(&golden).unwrap_or_default();
                if want.trim_end() != normal {
                    failures.push(format!(
                        "{name}: normalised to\n{normal}\nbut {} holds\n{}",
                        golden.display(),
                        want.trim_end()
                    ));
                }
                // Normalising is idempotent.
                assert_eq!(
                    pharos_scene::normalize(&normal).unwrap(),
                    normal,
                    "{name}: normalize(normalize(x))"
                );
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn v1_migration_keeps_the_transform_and_spaces_the_scales() {
    let doc = r#"{"formatVersion":1,"fragments":[{"hash":"1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f1f","points":3,
        "transform":[0,1,0,0, -1,0,0,0, 0,0,1,0, 0.5,-2,3,1]}],"scales":{"min":0.01,"max":0.16,"count":5}}"#;
    let s = pharos_scene::parse(doc).unwrap();
    assert_eq!(s.format_version, pharos_scene::FORMAT_VERSION);
    assert_eq!(s.fragments[0].id, "f1");
    // Column-major in, row-major out: the translation is the last column.
    assert_eq!(
        s.fragments[0].pose,
        [0.0, -1.0, 0.0, 0.5, 1.0, 0.0, 0.0, -2.0, 0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1.0]
    );
    let t = &s.analysis.scales;
    assert_eq!(t.len(), 5);
    for (i, want) in [0.01, 0.02, 0.04, 0.08, 0.16].iter().enumerate() {
        assert!((t[i] - want).abs() < 1e-12, "scale {i}: {} vs {want}", t[i]);
    }
}

#[test]
fn limits_refuse_oversized_documents() {
    let mut s = pharos_scene::Scene::empty();
    let limits = pharos_scene::Limits { fragments: 2, ..Default::default() };
    for i in 0..3 {
        s.fragments.push(pharos_scene::Fragment {
            id: format!("f{i}"),
            hash: "ab".repeat(32),
            name: String::new(),
            points: 1,
            has_color: false,
            has_normals: false,
            pose: pharos_scene::IDENTITY,
        });
    }
    let e = pharos_scene::validate(&s, &limits).unwrap_err();
    assert_eq!(e.to_string(), "fragments: more than 2 fragments");
    assert!(pharos_scene::validate(&s, &Default::default()).is_ok());
}
