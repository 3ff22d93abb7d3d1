//! The `ms_stream_*` functions (issue 17 item 3): a take streamed through the C ABI gives what the pipeline's
//! `StyleStream` gives, a stream outlives its model's `ms_model_free`, streams on several threads are
//! independent, and each bad argument gets its code and message.

use std::sync::Arc;

use motionstyle_ffi::*;
use motionstyle_mocap::Clip;
use motionstyle_pipeline::StyleStream;

use super::api::{c, fixture, last_error, path};

/// The frames `StyleStream` gives for `clip` in `style` at `intensity`, pushed one by one, rows one after
/// another; and its latency.
fn reference(clip: &Clip, style: &str, intensity: f64) -> (Vec<f64>, usize) {
    let model = Arc::new(fixture().model.clone());
    let mut s = StyleStream::new(model, style, intensity).unwrap();
    let mut out = Vec::new();
    let mut frame = vec![0.0; s.channels()];
    for row in clip.motion().rows() {
        s.push(&row.to_vec()).unwrap();
        while s.pull(&mut frame).unwrap() {
            out.extend_from_slice(&frame);
        }
    }
    s.finish().unwrap();
    while s.pull(&mut frame).unwrap() {
        out.extend_from_slice(&frame);
    }
    (out, s.latency_frames())
}

/// Streams `clip` through `stream` with the C calls, as an engine would: the frames out, rows one after another.
///
/// # Safety
/// `stream` is a live stream of `clip`'s channel count.
unsafe fn stream_through(stream: *mut MsStream, clip: &Clip) -> Vec<f64> {
    let n = clip.skeleton().num_channels();
    let mut out = Vec::new();
    let mut frame = vec![0.0; n];
    for row in clip.motion().rows() {
        let row = row.to_vec();
        // SAFETY: `row` has n values, `frame` n writable values; the stream is live (the caller's contract).
        unsafe {
            assert_eq!(
                ms_stream_push(stream, row.as_ptr(), n),
                MS_OK,
                "{}",
                last_error()
            );
            while ms_stream_pull(stream, frame.as_mut_ptr(), n) == 1 {
                out.extend_from_slice(&frame);
            }
        }
    }
    // SAFETY: as above.
    unsafe {
        assert_eq!(ms_stream_finish(stream), MS_OK, "{}", last_error());
        loop {
            match ms_stream_pull(stream, frame.as_mut_ptr(), n) {
                1 => out.extend_from_slice(&frame),
                0 => break,
                e => panic!("pull: {e} {}", last_error()),
            }
        }
    }
    out
}

#[test]
fn a_stream_gives_what_style_stream_gives_and_outlives_its_model() {
    let f = fixture();
    let (expected, latency) = reference(&f.walk, "happy", 0.8);
    assert_eq!(
        expected.len(),
        f.walk.motion().len(),
        "every frame comes out"
    );
    // SAFETY: valid arguments; the model is freed before the stream is used, which the stream survives (it
    // holds its own reference); each object is freed once.
    unsafe {
        let model = ms_model_load(path(&f.dir.join("model.json")).as_ptr());
        assert!(!model.is_null(), "{}", last_error());
        let stream = ms_stream_new(model, c("happy").as_ptr(), 0.8);
        assert!(!stream.is_null(), "{}", last_error());
        ms_model_free(model);
        assert_eq!(ms_stream_set_frame_time(stream, f.walk.frame_time()), MS_OK);
        let got = stream_through(stream, &f.walk);
        assert_eq!(got, expected);
        assert_eq!(ms_stream_latency_frames(stream), latency);
        assert!(
            latency >= 1,
            "the stream holds frames back until a cycle is known"
        );
        let rate = ms_stream_playback_rate(stream);
        assert!(rate.is_finite() && rate > 0.0, "{rate}");
        ms_stream_free(stream);
    }
}

#[test]
fn streams_on_threads_over_one_model_are_independent() {
    let f = fixture();
    // SAFETY: a valid path; the model is freed after every thread has joined.
    let model = unsafe { ms_model_load(path(&f.dir.join("model.json")).as_ptr()) };
    assert!(!model.is_null(), "{}", last_error());
    // A raw pointer is not Send; the model is read-only and outlives the threads, so sharing its address is safe.
    let shared = model as usize;
    let intensities = [0.0, 0.5, 1.0, 1.5];
    let handles: Vec<_> = intensities
        .iter()
        .map(|&w| {
            std::thread::spawn(move || {
                let walk = &fixture().walk;
                // SAFETY: `shared` is the live model; this thread's stream is its own, freed once.
                unsafe {
                    let stream = ms_stream_new(shared as *const MsModel, c("happy").as_ptr(), w);
                    assert!(!stream.is_null(), "{}", last_error());
                    let out = stream_through(stream, walk);
                    ms_stream_free(stream);
                    out
                }
            })
        })
        .collect();
    let outs: Vec<Vec<f64>> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    // SAFETY: made by ms_model_load, freed once, no stream uses it any more.
    unsafe { ms_model_free(model) };
    for (w, out) in intensities.iter().zip(&outs) {
        assert_eq!(out, &reference(&f.walk, "happy", *w).0, "intensity {w}");
    }
    assert_ne!(outs[0], outs[2], "the intensities differ");
}

#[test]
fn bad_stream_arguments_give_their_code_and_message() {
    let f = fixture();
    let n = f.model.skeleton().num_channels();
    let frame = f.walk.motion().row(0).to_vec();
    let mut out = vec![0.0; n];
    // SAFETY: every pointer is NULL, a live object of this library, or a buffer of the length passed (or
    // longer); each object is freed once.
    unsafe {
        let model = ms_model_load(path(&f.dir.join("model.json")).as_ptr());
        assert!(!model.is_null(), "{}", last_error());
        let happy = c("happy");

        assert!(ms_stream_new(std::ptr::null(), happy.as_ptr(), 1.0).is_null());
        assert_eq!(last_error(), "`model` is NULL");
        assert!(ms_stream_new(model, std::ptr::null(), 1.0).is_null());
        assert_eq!(last_error(), "`style` is NULL");
        assert!(ms_stream_new(model, c("nope").as_ptr(), 1.0).is_null());
        assert_eq!(
            last_error(),
            "unknown style `nope`; the model knows [\"happy\"]"
        );
        assert!(ms_stream_new(model, happy.as_ptr(), -1.0).is_null());
        assert_eq!(
            last_error(),
            "invalid parameter `intensity`: the weight of `happy` must be a finite number ≥ 0, got -1"
        );

        let s = ms_stream_new(model, happy.as_ptr(), 1.0);
        assert!(!s.is_null(), "{}", last_error());
        let null = std::ptr::null_mut::<MsStream>();
        assert_eq!(ms_stream_push(null, frame.as_ptr(), n), MS_ERR_NULL);
        assert_eq!(last_error(), "`stream` is NULL");
        assert_eq!(ms_stream_push(s, std::ptr::null(), n), MS_ERR_NULL);
        assert_eq!(last_error(), "`frame` is NULL");
        assert_eq!(ms_stream_push(s, frame.as_ptr(), n - 1), MS_ERR_ARGUMENT);
        assert_eq!(
            last_error(),
            format!(
                "`len` is {}: the stream's frames have {n} values (ms_model_channels)",
                n - 1
            )
        );
        let mut nan = frame.clone();
        nan[3] = f64::NAN;
        assert_eq!(ms_stream_push(s, nan.as_ptr(), n), MS_ERR_ARGUMENT);
        assert!(
            last_error().starts_with("invalid parameter `frame`: "),
            "{}",
            last_error()
        );
        assert_eq!(ms_stream_pull(s, out.as_mut_ptr(), n + 1), MS_ERR_ARGUMENT);
        assert_eq!(
            last_error(),
            format!(
                "`len` is {}: the stream's frames have {n} values (ms_model_channels)",
                n + 1
            )
        );
        assert_eq!(ms_stream_pull(s, std::ptr::null_mut(), n), MS_ERR_NULL);
        assert_eq!(last_error(), "`out` is NULL");
        assert_eq!(ms_stream_pull(null, out.as_mut_ptr(), n), MS_ERR_NULL);
        assert_eq!(
            ms_stream_pull(s, out.as_mut_ptr(), n),
            0,
            "nothing pushed yet"
        );
        assert_eq!(
            ms_stream_set_latency(null, MS_LATENCY_ONE_CYCLE),
            MS_ERR_NULL
        );
        assert_eq!(ms_stream_set_latency(s, 2), MS_ERR_ARGUMENT);
        assert_eq!(
            last_error(),
            "`latency` is 2: MS_LATENCY_ONE_CYCLE (0) or MS_LATENCY_CYCLE_CLOSED (1)"
        );
        assert_eq!(ms_stream_set_latency(s, MS_LATENCY_ONE_CYCLE), MS_OK);
        assert_eq!(ms_stream_set_frame_time(s, 0.0), MS_ERR_ARGUMENT);
        assert!(
            last_error().starts_with("invalid parameter `frame_time`: "),
            "{}",
            last_error()
        );
        // The character's skeleton, from a clip on it: the model's layout, or an error naming the mismatch.
        let own = ms_clip_load(path(&f.dir.join("neutral.bvh")).as_ptr());
        let other = ms_clip_load(path(&fewer_joints(f)).as_ptr());
        assert!(!own.is_null() && !other.is_null(), "{}", last_error());
        assert_eq!(ms_stream_set_skeleton(null, own), MS_ERR_NULL);
        assert_eq!(ms_stream_set_skeleton(s, std::ptr::null()), MS_ERR_NULL);
        assert_eq!(last_error(), "`clip` is NULL");
        assert_eq!(ms_stream_set_skeleton(s, other), MS_ERR_SKELETON);
        assert!(
            last_error().contains("the stream's skeleton"),
            "{}",
            last_error()
        );
        assert_eq!(ms_stream_set_skeleton(s, own), MS_OK);
        ms_clip_free(other);
        assert_eq!(ms_stream_push(s, frame.as_ptr(), n), MS_OK);
        assert_eq!(ms_stream_set_skeleton(s, own), MS_ERR_ARGUMENT);
        assert_eq!(
            last_error(),
            "invalid parameter `skeleton`: the skeleton is set before the first frame is pushed"
        );
        ms_clip_free(own);
        assert_eq!(ms_stream_set_frame_time(s, 1.0 / 60.0), MS_ERR_ARGUMENT);
        assert_eq!(
            last_error(),
            "invalid parameter `frame_time`: the frame time is set before the first frame is pushed"
        );
        assert_eq!(
            ms_stream_set_latency(s, MS_LATENCY_CYCLE_CLOSED),
            MS_ERR_ARGUMENT
        );
        assert_eq!(
            last_error(),
            "invalid parameter `latency`: the latency is set before the first frame is pushed"
        );
        assert_eq!(
            ms_stream_set_style(s, c("nope").as_ptr(), 1.0, 0.5),
            MS_ERR_UNKNOWN_STYLE
        );
        assert_eq!(
            last_error(),
            "unknown style `nope`; the model knows [\"happy\"]"
        );
        assert_eq!(
            ms_stream_set_style(s, happy.as_ptr(), 1.0, -1.0),
            MS_ERR_ARGUMENT
        );
        assert_eq!(
            last_error(),
            "invalid parameter `blend_seconds`: must be a finite number of seconds ≥ 0, got -1"
        );
        assert_eq!(
            ms_stream_set_style(s, std::ptr::null(), 1.0, 0.5),
            MS_ERR_NULL
        );
        assert_eq!(last_error(), "`style` is NULL");
        assert_eq!(ms_stream_set_style(s, happy.as_ptr(), 0.5, 0.5), MS_OK);
        assert_eq!(ms_stream_finish(null), MS_ERR_NULL);
        assert_eq!(ms_stream_latency_frames(std::ptr::null()), 0);
        assert_eq!(last_error(), "`stream` is NULL");
        assert_eq!(ms_stream_playback_rate(std::ptr::null()), 0.0);
        assert_eq!(ms_stream_finish(s), MS_OK);
        assert_eq!(ms_stream_push(s, frame.as_ptr(), n), MS_ERR_ARGUMENT);
        assert_eq!(
            last_error(),
            "invalid parameter `frame`: the stream was finished; start a new one"
        );
        ms_stream_free(s);
        ms_stream_free(null);
        ms_model_free(model);
    }
}

/// A BVH file of the fixture's walk without its skeleton's last joint (another layout than the model's).
fn fewer_joints(f: &super::api::Fixture) -> std::path::PathBuf {
    use motionstyle_mocap::{Skeleton, bvh};
    let sk = f.walk.skeleton();
    let joints = sk.joints();
    let fewer = Skeleton::new(joints[..joints.len() - 1].to_vec()).unwrap();
    let motion = f
        .walk
        .motion()
        .slice(ndarray::s![.., ..fewer.num_channels()])
        .to_owned();
    let clip = Clip::new(fewer, f.walk.frame_time(), motion).unwrap();
    let file = f.dir.join("fewer-joints.bvh");
    bvh::write_file(&file, &clip, &bvh::WriteOptions::new()).unwrap();
    file
}
