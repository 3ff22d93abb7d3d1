/*
 * motionstyle.h: the C ABI of motionstyle (crate motionstyle-ffi, library motionstyle_ffi).
 *
 * Classify and translate the style of human motion (Etemad & Arya 2013) from C, C++, C# (P/Invoke), Unreal or
 * Godot (GDExtension). Link with -lmotionstyle_ffi (shared: libmotionstyle_ffi.so / .dylib / motionstyle_ffi.dll;
 * static: libmotionstyle_ffi.a, which also needs -lpthread -ldl -lm on Linux).
 *
 * Conventions
 *  - Objects are opaque pointers made by *_load and released by *_free (NULL is ignored by *_free).
 *  - On failure a pointer function returns NULL, a count function returns 0, an int function returns a
 *    negative MS_ERR_* code; ms_last_error() then says why, in UTF-8. Nothing crashes on NULL pointers,
 *    non-UTF-8 strings, wrong lengths or indices, unknown styles or bad files, and no Rust panic crosses the
 *    boundary (one would be MS_ERR_PANIC).
 *  - Paths and styles are UTF-8, NUL-terminated.
 *  - A model is read-only once loaded: many threads may use one model at once. Objects are independent.
 *  - A stream is used by one thread at a time; streams over one model may run on many threads at once. A stream
 *    holds its own reference to its model: ms_model_free while streams live is safe (the model goes with the
 *    last of them).
 *  - The caller guarantees that non-NULL pointers are live objects of this library, not yet freed.
 *
 * This header is checked against the library's code by a test (crates/motionstyle-ffi/tests/it/header.rs):
 * every function of the library is declared here with the same signature, and the codes have the same values.
 */
#ifndef MOTIONSTYLE_H
#define MOTIONSTYLE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes of the int-returning functions. */
#define MS_OK 0
#define MS_ERR_NULL (-1)          /* a pointer argument was NULL */
#define MS_ERR_UTF8 (-2)          /* a string argument was not UTF-8 */
#define MS_ERR_ARGUMENT (-3)      /* out of range: a length, an index, an intensity, an output that is the input */
#define MS_ERR_UNKNOWN_STYLE (-4) /* a style the model does not know or translate into */
#define MS_ERR_FILE (-5)          /* a motion file that cannot be read, parsed or written */
#define MS_ERR_MODEL (-6)         /* a model file that cannot be read or is damaged */
#define MS_ERR_SKELETON (-7)      /* a take whose skeleton is not the model's */
#define MS_ERR_FAILED (-8)        /* another failure (e.g. a take without a gait cycle) */
#define MS_ERR_PANIC (-99)        /* a bug: a panic caught at the boundary */

/* A fitted style model. */
typedef struct MsModel MsModel;
/* A motion take and its frames. */
typedef struct MsClip MsClip;
/* A live style stream: one per character. */
typedef struct MsStream MsStream;

/* This thread's last failure, UTF-8; "" before any. Never NULL. Valid until the next call on this thread. */
const char *ms_last_error(void);

/* Reads a model file (written by `motionstyle train` or `motionstyle demo`). NULL on failure. */
MsModel *ms_model_load(const char *path);
/* Frees a model; NULL is ignored. */
void ms_model_free(MsModel *model);
/* Values per frame the model expects (its skeleton's channels); 0 for NULL. */
size_t ms_model_channels(const MsModel *model);

/* Reads a .bvh take. NULL on failure (an .amc needs ms_clip_load_amc). */
MsClip *ms_clip_load(const char *path);
/* Reads an .amc take with its .asf skeleton; fps 0 means 120 (CMU's rate). NULL on failure. */
MsClip *ms_clip_load_amc(const char *amc_path, const char *asf_path, double fps);
/* Frees a clip (and the frame pointers it gave); NULL is ignored. */
void ms_clip_free(MsClip *clip);
/* Frames of the clip; 0 for NULL. */
size_t ms_clip_frames(const MsClip *clip);
/* Values per frame of the clip, in the file's channel order; 0 for NULL. */
size_t ms_clip_channels(const MsClip *clip);
/* Frame `index` (0-based): ms_clip_channels(clip) doubles, valid until ms_clip_free. NULL when out of range. */
const double *ms_clip_frame(const MsClip *clip, size_t index);

/* Translates the BVH take in_path into `style` at `intensity` (0: the input, 1: the translation) and writes
 * the result as BVH to out_path (never over the input). MS_OK or a negative MS_ERR_* code. */
int ms_translate_bvh(const MsModel *model, const char *in_path, const char *style, double intensity,
                     const char *out_path);

/* Live streams (one per character): push one neutral frame per engine frame, pull styled frames in order.
 *
 *   MsStream *s = ms_stream_new(model, "happy", 1.0);
 *   ms_stream_set_frame_time(s, 1.0 / 60);            (optional, before the first push; default the model's)
 *   ms_stream_set_latency(s, MS_LATENCY_CYCLE_CLOSED); (optional, before the first push; see below)
 *   ms_stream_set_skeleton(s, clip_on_the_character); (optional, before the first push)
 *   every frame: ms_stream_push(s, pose, n); while (ms_stream_pull(s, out, n) == 1) apply(out);
 *   at the end:  ms_stream_finish(s); while (ms_stream_pull(s, out, n) == 1) apply(out);
 *   ms_stream_free(s);
 *
 * n is ms_model_channels(model); frames are in the model's channel layout (the skeleton it was trained on). */

/* A stream into `style` at `intensity` (0: the input, 1: the translation). NULL on failure (unknown style,
 * bad intensity, NULL argument). May outlive `model`. */
MsStream *ms_stream_new(const MsModel *model, const char *style, double intensity);
/* Frees a stream; NULL is ignored. */
void ms_stream_free(MsStream *stream);
/* Seconds between pushed frames (default: the model's); only before the first push. MS_OK or MS_ERR_*. */
int ms_stream_set_frame_time(MsStream *stream, double seconds);
/* The skeleton of the character the engine animates, from a clip on it (its bone offsets; joints and channels
 * must be the model's): foot strikes are then found where the offline translation finds them. Default: the
 * model's skeleton. Only before the first push; the clip may be freed afterwards. MS_OK or MS_ERR_*. */
int ms_stream_set_skeleton(MsStream *stream, const MsClip *clip);
/* When frames leave a stream (ms_stream_set_latency). MS_LATENCY_ONE_CYCLE (the default): at most one gait
 * cycle after their push, a cycle's first frames (until its strike is confirmed, about 0.2 s) taking the last
 * cycle's change. MS_LATENCY_CYCLE_CLOSED: once their cycle has closed (one cycle, the strike's confirmation and
 * the seam blend), every frame with its own cycle's change, as the offline translation that keeps the timing. */
#define MS_LATENCY_ONE_CYCLE 0
#define MS_LATENCY_CYCLE_CLOSED 1
/* Sets when frames leave the stream; only before the first push. MS_OK or MS_ERR_ARGUMENT. */
int ms_stream_set_latency(MsStream *stream, int latency);
/* Pushes one frame of len = ms_model_channels(model) doubles. MS_OK, or < 0 (wrong len, NaN, NULL). */
int ms_stream_push(MsStream *stream, const double *frame, size_t len);
/* Pulls the next styled frame into out (len doubles): 1 written, 0 none ready yet, < 0 error. */
int ms_stream_pull(MsStream *stream, double *out, size_t len);
/* End of input: every held frame becomes ready to pull. MS_OK or < 0. */
int ms_stream_finish(MsStream *stream);
/* Changes style or intensity mid-stream with a crossfade of blend_seconds. MS_OK or < 0 (old style kept). */
int ms_stream_set_style(MsStream *stream, const char *style, double intensity, double blend_seconds);
/* Largest push-to-ready delay so far, in frames (see ms_stream_set_latency); 0 for NULL. */
size_t ms_stream_latency_frames(const MsStream *stream);
/* The style's tempo over the input's: a playback-rate hint for the engine; 0 for NULL. */
double ms_stream_playback_rate(const MsStream *stream);

#ifdef __cplusplus
}
#endif

#endif /* MOTIONSTYLE_H */
