//! Fuzz target `obj`: bytes into liar_gpu::fuzzing::obj, which must return
//! (Ok or an error) without a panic, a hang or an allocation beyond the
//! readers' caps.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = liar_gpu::fuzzing::obj(data);
});
