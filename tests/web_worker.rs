//! The web bindings in a dedicated worker, where the page's parsing runs
//! (`wasm-pack test --headless --chrome --mode no-install`).
#![cfg(all(target_arch = "wasm32", target_os = "unknown"))]

mod web_common;

use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn runs_in_a_worker() {
    let global = js_sys::global();
    assert!(js_sys::Reflect::has(&global, &"importScripts".into()).unwrap());
    assert!(!js_sys::Reflect::has(&global, &"document".into()).unwrap());
}

#[wasm_bindgen_test]
fn ascii_parse_and_convert() {
    web_common::ascii_parse_and_convert();
}

#[wasm_bindgen_test]
fn binary_parse_and_convert() {
    web_common::binary_parse_and_convert();
}

#[wasm_bindgen_test]
fn sequence_convention() {
    web_common::sequence_convention();
}

#[wasm_bindgen_test]
fn crouch_on_a_floor() {
    web_common::crouch_on_a_floor();
}

#[wasm_bindgen_test]
fn natural_frame_order() {
    web_common::natural_frame_order();
}

#[wasm_bindgen_test]
fn malformed_files_are_named_errors() {
    web_common::malformed_files_are_named_errors();
}

mod tiny_fit;

mod pipeline {
    //! The sequence pipeline through the worker's entry point, against the native reference.
    use super::tiny_fit::{self, Summary};
    use super::web_common::message;
    use bodyfuse::web::{fit_sequence_js, parse_fit_options};
    use js_sys::{Array, Function, Int32Array, Object, Reflect, Uint8Array};
    use std::cell::RefCell;
    use std::rc::Rc;
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;
    use wasm_bindgen_test::*;

    fn js_files(files: &[(String, Vec<u8>)]) -> Array {
        let out = Array::new();
        for (name, bytes) in files {
            let entry = Object::new();
            Reflect::set(&entry, &"name".into(), &name.as_str().into()).unwrap();
            Reflect::set(&entry, &"bytes".into(), &Uint8Array::from(bytes.as_slice())).unwrap();
            out.push(&entry);
        }
        out
    }

    fn field(event: &JsValue, key: &str) -> JsValue {
        Reflect::get(event, &key.into()).unwrap()
    }

    /// A progress callback that keeps `kind:stage:frame` of every event and sets the cancel
    /// flag once `cancel_after` iteration events have arrived.
    fn recorder(
        flag: &Int32Array,
        cancel_after: Option<usize>,
    ) -> (Closure<dyn FnMut(JsValue)>, Rc<RefCell<Vec<String>>>) {
        let seen = Rc::new(RefCell::new(Vec::new()));
        let (log, flag) = (seen.clone(), flag.clone());
        let closure = Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
            let kind = field(&event, "kind").as_string().unwrap_or_default();
            let stage = field(&event, "stage").as_string().unwrap_or_default();
            let frame = field(&event, "frame")
                .as_f64()
                .map_or("-".into(), |f| f.to_string());
            let mut log = log.borrow_mut();
            log.push(format!("{kind}:{stage}:{frame}"));
            let iterations = log.iter().filter(|e| e.starts_with("iteration:")).count();
            if cancel_after.is_some_and(|n| iterations >= n) {
                js_sys::Atomics::store(&flag, 0, 1).unwrap();
            }
        });
        (closure, seen)
    }

    fn now_s() -> f64 {
        js_sys::Date::now() / 1000.0
    }

    #[wasm_bindgen_test]
    fn tiny_sequence_matches_the_native_reference() {
        let settings = parse_fit_options(tiny_fit::WEB_OPTIONS).unwrap();
        assert_eq!(
            settings.options,
            tiny_fit::options(),
            "the web options map to the native ones"
        );
        let kept = parse_fit_options(r#"{"effort":"preview","keepFloor":true}"#).unwrap();
        assert_eq!(kept.options.floor, None, "keepFloor keeps every point");
        let shod = parse_fit_options(r#"{"footwear":"shoes"}"#).unwrap();
        assert_eq!(shod.options.footwear, bodyfuse::fit::Footwear::Shoes);
        let sandals = parse_fit_options(r#"{"footwear":"sandals"}"#).unwrap_err();
        assert!(sandals.contains("footwear"), "{sandals}");
        assert!(
            settings.options.floor.is_some(),
            "the floor is dropped by default"
        );
        let files = js_files(&tiny_fit::files());
        let flag = Int32Array::new_with_length(1);
        let (callback, seen) = recorder(&flag, None);
        let start = now_s();
        let result = fit_sequence_js(
            &files,
            tiny_fit::WEB_OPTIONS,
            Some(callback.as_ref().unchecked_ref::<Function>().clone()),
            Some(flag),
        )
        .unwrap_or_else(|e| panic!("the tiny sequence fits: {}", message(e)));
        let seconds = now_s() - start;

        let summary = Summary::of(result.sequence_result());
        let reference = Summary::from_json(include_str!("data/tiny_fit_reference.json"));
        let (diff, what) = summary.max_difference(&reference);
        console_log!(
            "wasm tiny fit: {seconds:.2} s in the binding ({:.2} s pipeline); largest difference to the native reference {diff:e} ({what})",
            result.seconds()
        );
        assert!(
            diff <= tiny_fit::TOLERANCE,
            "wasm differs from native by {diff:e} ({what})"
        );

        // Progress: every stage starts and finishes in order, iterations name stage and frame.
        let seen = seen.borrow();
        let stages: Vec<&str> = seen
            .iter()
            .filter_map(|e| e.strip_prefix("stageStarted:"))
            .map(|s| s.trim_end_matches(":-"))
            .collect();
        assert_eq!(
            stages,
            [
                "input",
                "alignment",
                "segmentation",
                "poses",
                "fusion_scan",
                "fusion_shape",
                "tracking"
            ]
        );
        for frame in 0..tiny_fit::FRAMES {
            for stage in ["alignment", "tracking"] {
                let tag = format!("iteration:{stage}:{frame}");
                assert!(seen.contains(&tag), "no {tag} in {seen:?}");
            }
        }
        assert!(
            seen.iter().any(|e| e == "iteration:fusion_shape:-"),
            "{seen:?}"
        );
        assert_eq!(
            seen.last().map(String::as_str),
            Some("stageFinished:tracking:-")
        );

        // The arrays and files the worker transfers.
        let n = summary.vertices as u32;
        assert_eq!(result.frame_count(), tiny_fit::FRAMES as u32);
        for k in 0..result.frame_count() {
            assert_eq!(result.frame_status(k).unwrap(), "fitted");
            assert_eq!(result.frame_index(k).unwrap(), k);
            let body = result.frame_body(k).unwrap().expect("a body");
            assert_eq!(body.length(), 3 * n);
            let sample = &summary.frames[k as usize].body_sample[1];
            let got = body.get_index(3 * tiny_fit::STRIDE as u32);
            assert!(
                (f64::from(got) - sample[0]).abs() < 1e-6,
                "{got} vs {sample:?}"
            );
        }
        assert!(result.frame_body(9).is_err());
        assert_eq!(result.fusion_shape().length(), 3 * n);
        let faces = result.faces();
        assert_eq!(faces.length() % 3, 0);
        assert!(faces.to_vec().iter().all(|&i| i < n));
        let paths: Vec<String> = (0..result.file_count())
            .map(|i| result.file_path(i).unwrap())
            .collect();
        for want in ["result.glb", "result.json", "fusion_shape.ply"] {
            assert!(paths.iter().any(|p| p == want), "no {want} in {paths:?}");
        }
        let bytes = |path: &str| {
            let i = paths.iter().position(|p| p == path).unwrap() as u32;
            result.file_bytes(i).unwrap().to_vec()
        };
        assert_eq!(&bytes("result.glb")[..4], b"glTF");
        let json: serde_json::Value = serde_json::from_slice(&bytes("result.json")).unwrap();
        assert!(json.is_object(), "{json}");
    }

    #[wasm_bindgen_test]
    fn the_cancel_flag_stops_the_fit() {
        let files = js_files(&tiny_fit::files());
        let flag = Int32Array::new_with_length(1);
        let (callback, seen) = recorder(&flag, Some(2));
        let err = match fit_sequence_js(
            &files,
            tiny_fit::WEB_OPTIONS,
            Some(callback.as_ref().unchecked_ref::<Function>().clone()),
            Some(flag),
        ) {
            Ok(_) => panic!("a cancelled fit should not finish"),
            Err(e) => e.dyn_into::<js_sys::Error>().unwrap(),
        };
        assert_eq!(String::from(err.name()), "AbortError");
        assert!(String::from(err.message()).contains("cancelled"));
        // The run stopped at the flag: no event after the iteration that set it.
        let seen = seen.borrow();
        assert!(seen.last().unwrap().starts_with("iteration:"), "{seen:?}");
        assert!(!seen.iter().any(|e| e.contains("tracking")), "{seen:?}");

        // A flag already set stops the run before its first event.
        let set = Int32Array::new_with_length(1);
        set.set_index(0, 1);
        let err = fit_sequence_js(&files, tiny_fit::WEB_OPTIONS, None, Some(set))
            .err()
            .unwrap();
        assert_eq!(
            String::from(err.dyn_into::<js_sys::Error>().unwrap().name()),
            "AbortError"
        );
    }

    #[wasm_bindgen_test]
    fn bad_input_and_options_are_named_errors() {
        let mut files = tiny_fit::files();
        files.truncate(1);
        files.push((
            "broken.ply".into(),
            b"ply\nformat ascii 1.0\nend_he".to_vec(),
        ));
        // A file that cannot be read is named in the error.
        let only_bad = js_files(&files[1..]);
        let err = message(fit_sequence_js(&only_bad, "{}", None, None).err().unwrap());
        assert!(err.contains("broken.ply"), "{err}");
        for (options, names) in [
            (r#"{"effort":"fast"}"#, "effort"),
            (r#"{"units":"feet"}"#, "feet"),
            (r#"{"frames":"a:b"}"#, "frames"),
            (r#"{"allcloth":true}"#, "allcloth"),
            (r#"{"weights":"fit=-1"}"#, "fit"),
            ("not json", "fit options"),
        ] {
            let err = message(
                fit_sequence_js(&only_bad, options, None, None)
                    .err()
                    .unwrap(),
            );
            assert!(err.contains(names), "{options}: {err}");
        }
        let err = message(
            fit_sequence_js(&Array::new(), "{}", None, None)
                .err()
                .unwrap(),
        );
        assert!(err.contains("no files"), "{err}");
        let nameless = Array::of1(&Object::new());
        let err = message(fit_sequence_js(&nameless, "{}", None, None).err().unwrap());
        assert!(err.contains("file 0"), "{err}");
    }
}
