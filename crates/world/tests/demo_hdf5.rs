//! `demo.hdf5`: files h5py wrote (plain and gzip-chunked), round trips, and broken files.
//!
//! The fixtures come from `tests/fixtures/make_demo_hdf5.py`: T = 12 frames, 9-wide states with
//! `states[t, j] = t + j / 100` and `actions[t, k] = -(t + k / 10)`.

use std::path::{Path, PathBuf};

use cerebra_world::demo::{ACTIONS, Demo, STATES, Table};

use cerebra_testkit::Scratch;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn scratch(name: &str) -> Scratch {
    let d = Scratch::new(&format!("cerebra-demo-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn assert_fixture_values(d: &Demo) {
    assert_eq!((d.states.rows(), d.states.width), (12, 9));
    assert_eq!((d.actions.rows(), d.actions.width), (12, 7));
    for t in 0..12 {
        for j in 0..9 {
            assert_eq!(d.states.row(t).unwrap()[j], t as f64 + j as f64 / 100.0);
        }
        for k in 0..7 {
            assert_eq!(d.actions.row(t).unwrap()[k], -(t as f64 + k as f64 / 10.0));
        }
    }
}

#[test]
fn reads_what_h5py_writes_by_default() {
    assert_fixture_values(&Demo::read(&fixture("demo_plain.hdf5")).unwrap());
}

#[test]
fn reads_gzip_chunked_datasets() {
    assert_fixture_values(&Demo::read(&fixture("demo_gzip.hdf5")).unwrap());
}

#[test]
fn reads_robomimic_layout_in_the_hdf5_1_10_format() {
    // Superblock v3, long string attributes, an obs group, other datasets and demos around the two
    // that are read, and chunks that do not divide the datasets evenly.
    assert_fixture_values(&Demo::read(&fixture("demo_robomimic.hdf5")).unwrap());
}

#[test]
fn hdf5_2_newest_layout_is_a_clean_error() {
    // HDF5 2.x with libver="latest" writes chunked datasets with data layout messages v5, which
    // hdf5-pure cannot read (contiguous ones it writes as before, and those read fine).
    let e = Demo::read(&fixture("demo_layout_v5.hdf5")).unwrap_err();
    assert_eq!(e.dataset, Some(STATES), "{e}");
    assert!(e.to_string().contains("demo_layout_v5.hdf5"), "{e}");
    assert!(e.to_string().contains("layout version"), "{e}");
}

#[test]
fn write_then_read_is_the_identity() {
    let d = Demo::read(&fixture("demo_gzip.hdf5")).unwrap();
    let dir = scratch("roundtrip");
    let path = dir.join("demo.hdf5");
    d.write(&path).unwrap();
    assert_eq!(Demo::read(&path).unwrap(), d);
}

#[test]
fn anchor_states_are_the_rows_at_the_start_frames() {
    let path = fixture("demo_plain.hdf5");
    let d = Demo::read(&path).unwrap();
    let a = d.anchor_states(&path, &[0, 5, 11]).unwrap();
    assert_eq!(a.width, 9);
    assert_eq!(a.states[1], d.states.row(5).unwrap());
    let e = d.anchor_states(&path, &[0, 12]).unwrap_err().to_string();
    assert!(e.contains("demo_plain.hdf5"), "{e}");
    assert!(e.contains(STATES), "{e}");
    assert!(e.contains("step 2 starts at frame 12"), "{e}");
}

#[test]
fn truncated_and_corrupt_files_name_the_file() {
    let dir = scratch("broken");
    let bytes = std::fs::read(fixture("demo_gzip.hdf5")).unwrap();
    let mut cases: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), Vec::new()),
        ("garbage".into(), b"not an hdf5 file at all".repeat(40)),
    ];
    for cut in [8, 100, 600, bytes.len() / 2, bytes.len() - 200] {
        cases.push((format!("cut at {cut}"), bytes[..cut].to_vec()));
    }
    // Flipped bytes all over the file: every outcome is a value or a clean error, never a panic.
    for at in (0..bytes.len()).step_by(97) {
        let mut b = bytes.clone();
        b[at] ^= 0xff;
        cases.push((format!("flipped at {at}"), b));
    }
    let path = dir.join("demo.hdf5");
    for (what, b) in cases {
        let truncated = what.starts_with("cut") || what == "empty" || what == "garbage";
        match Demo::from_bytes(&path, b) {
            Ok(d) => assert!(!truncated, "{what}: read {} rows", d.states.rows()),
            Err(e) => assert!(
                e.to_string().starts_with(&path.display().to_string()),
                "{what}: {e}"
            ),
        }
    }
}

#[test]
fn missing_and_misshapen_datasets_are_named() {
    let dir = scratch("shapes");
    let path = dir.join("demo.hdf5");
    // Actions 6 wide.
    let bad = Demo {
        states: Table::new(3, vec![0.0; 6]),
        actions: Table::new(6, vec![0.0; 12]),
    };
    bad.write(&path).unwrap();
    let e = Demo::read(&path).unwrap_err();
    assert_eq!(e.dataset, Some(ACTIONS));
    assert!(e.to_string().contains("6 wide"), "{e}");
    // A file whose demonstration is demo_0 (robomimic's first index), not demo_1.
    let e = Demo::read(&fixture("demo_0_only.hdf5")).unwrap_err();
    assert_eq!(e.dataset, Some(STATES), "{e}");
    assert!(e.to_string().contains("cannot open"), "{e}");
    let e = Demo::read(&dir.join("absent.hdf5")).unwrap_err();
    assert!(e.to_string().contains("cannot read"), "{e}");
}
