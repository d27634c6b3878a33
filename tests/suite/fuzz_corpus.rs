//! The fuzz targets' committed corpus (fuzz/corpus/TARGET/, every crash
//! the fuzzer found included, fixed) replayed on stable: each input gives
//! `Ok` or an error, never a panic (issue 21, item 5; docs/testing.md).

#[test]
fn the_fuzz_corpus_replays_without_a_panic() {
    let root = crate::common::repo().join("fuzz/corpus");
    let mut total = 0;
    for (name, entry) in liar_gpu::fuzzing::TARGETS {
        let dir = root.join(name);
        let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).map(|e| e.unwrap().path()).collect();
        files.sort();
        assert!(!files.is_empty(), "no corpus for `{name}`");
        for f in files {
            let bytes = std::fs::read(&f).unwrap();
            let t = std::time::Instant::now();
            let _ = entry(&bytes);
            let dt = t.elapsed().as_secs_f64();
            assert!(dt < 10.0, "{}: {dt:.1} s", f.display());
            total += 1;
        }
    }
    eprintln!("replayed {total} corpus inputs");
}
